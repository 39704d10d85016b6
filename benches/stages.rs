//! Prints how long stages 1 and 2 take on a machined part at several mesh sizes: the part
//! (default `fixtures/combo/two_pockets_boss.raw.ply`, a block with two pockets and a boss)
//! is remeshed isotropically to about `N` vertices, then the operator (cotangent weights,
//! mixed Voronoi mass, intrinsic Delaunay flips), the 300 smallest eigenpairs (to the
//! pipeline's solver parameters, `Params::spectrum`, unless `--tol` is given) and the heat
//! retention (level and value of every vertex) are timed, each with the solver's breakdown.
//!
//! ```text
//! cargo bench --bench stages                          # about 5k, 20k and 80k vertices
//! cargo bench --bench stages -- --sizes 20000 --runs 3 --mesh fixtures/combo/plate_mix.raw.ply
//! cargo bench --bench stages -- --sizes 20000 --tol 1e-8 --block 16 --subspace 0   # solver options
//! cargo bench --bench stages -- --sizes 20000 --tol 1e-6 --accuracy   # retention vs a 1e-10 spectrum
//! cargo bench --bench stages -- --sizes 1000000 --end-to-end-only     # a scan-sized part
//! cargo bench --bench stages -- --sizes 1000000 --end-to-end-only --cache /tmp/st-bench
//! ```
//!
//! `--cache DIR` keeps each size's remeshed test mesh in `DIR` (exact `f64` positions, a
//! private format) and reuses it on the next run: making the 1M-vertex mesh takes longer
//! than recognizing it.
//!
//! The remeshing is not part of the figure (a mesh that is already fine enough skips it).
//! Each size ends with the whole recognition (`recognize` with the default parameters, its
//! heat stages on a proxy when the mesh is finer than `proxy_vertices`), end to end.

use shape_terra::heat::{HeatParams, retention};
use shape_terra::laplacian::{Operator, OperatorParams};
use shape_terra::mesh::Mesh;
use shape_terra::mesh::remesh::{EdgeLength, RemeshParams, remesh};
use shape_terra::pipeline::{Params, Silent, recognize_with_signature};
use shape_terra::spectrum::{Spectrum, SpectrumParams, smallest_eigenpairs};
use std::path::PathBuf;
use std::time::Instant;

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The process's peak resident memory (Linux `VmHWM`), in GiB; NaN where unknown.
fn peak_resident_gib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / (1024.0 * 1024.0))
}

/// The remeshed test mesh for `key`, from `cache` when it holds it, else made by `make` (and
/// stored there when a cache folder is given). The file: vertex and triangle counts as `u64`,
/// then the positions as `f64` and the corners as `u32`, little-endian.
fn cached(cache: Option<&PathBuf>, key: &str, make: impl FnOnce() -> Mesh) -> Mesh {
    let Some(dir) = cache else { return make() };
    let path = dir.join(format!("{key}.mesh"));
    if let Ok(bytes) = std::fs::read(&path) {
        let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap()) as usize;
        let (nv, nf) = (u64_at(0), u64_at(8));
        let mut at = 16;
        let mut positions = Vec::with_capacity(nv);
        for _ in 0..nv {
            let mut p = [0.0; 3];
            for c in p.iter_mut() {
                *c = f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
                at += 8;
            }
            positions.push(p);
        }
        let mut triangles = Vec::with_capacity(nf);
        for _ in 0..nf {
            let mut t = [0u32; 3];
            for c in t.iter_mut() {
                *c = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
                at += 4;
            }
            triangles.push(t);
        }
        return Mesh::new(positions, triangles);
    }
    let m = make();
    let mut bytes = Vec::with_capacity(16 + 24 * m.n_vertices() + 12 * m.n_faces());
    bytes.extend_from_slice(&(m.n_vertices() as u64).to_le_bytes());
    bytes.extend_from_slice(&(m.n_faces() as u64).to_le_bytes());
    for p in &m.positions {
        for c in p {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in &m.triangles {
        for c in t {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    std::fs::create_dir_all(dir).expect("cache folder");
    std::fs::write(&path, bytes).expect("cache file");
    m
}

/// CPU seconds (user and system, all threads) the process has used so far, from
/// `/proc/self/stat`; NaN where unknown. On a shared machine this moves less than the wall
/// clock: a second job on the same cores stretches wall time, not so much our own work.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // After the command name in parentheses: state is field 3, utime and stime 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |x| x.1);
    let f: Vec<f64> = rest
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|x| x.parse().ok())
        .collect();
    if f.len() == 2 {
        (f[0] + f[1]) / 100.0 // USER_HZ, 100 on Linux
    } else {
        f64::NAN
    }
}

/// `m` renumbered along a Morton (Z-order) curve of its vertices, triangles sorted by their
/// smallest new corner: the memory order of a mesh that came from a grid (a scan's
/// reconstruction), against the remesher's order of creation.
fn morton_ordered(m: &Mesh) -> Mesh {
    let b = m.bbox().expect("bbox");
    let key = |p: [f64; 3]| {
        let mut k = 0u64;
        let q: Vec<u64> = (0..3)
            .map(|i| {
                let t = (p[i] - b.min[i]) / (b.max[i] - b.min[i]).max(1e-300);
                (t * 2097151.0) as u64
            })
            .collect();
        for bit in 0..21 {
            for (i, &c) in q.iter().enumerate() {
                k |= ((c >> bit) & 1) << (3 * bit + i);
            }
        }
        k
    };
    let mut order: Vec<u32> = (0..m.n_vertices() as u32).collect();
    order.sort_by_key(|&v| key(m.positions[v as usize]));
    let mut new_id = vec![0u32; m.n_vertices()];
    for (i, &v) in order.iter().enumerate() {
        new_id[v as usize] = i as u32;
    }
    let positions = order.iter().map(|&v| m.positions[v as usize]).collect();
    let mut triangles: Vec<[u32; 3]> = m
        .triangles
        .iter()
        .map(|t| t.map(|v| new_id[v as usize]))
        .collect();
    triangles.sort_by_key(|t| *t.iter().min().unwrap());
    Mesh::new(positions, triangles)
}

fn main() {
    let mut sizes = vec![5000usize, 20000, 80000];
    let mut runs = 1usize;
    let mut mesh = PathBuf::from("fixtures/combo/two_pockets_boss.raw.ply");
    // The pipeline's tolerance unless --tol says otherwise: the figure is stage 1 + 2 as
    // `shape-terra recognize` runs it.
    let mut sp: SpectrumParams = shape_terra::Params::default().spectrum;
    // With --accuracy, each run's retention is also compared with one computed from a
    // spectrum converged to 1e-10 (the solver's tolerance against what stage 2 needs).
    let mut accuracy = false;
    // With --end-to-end-only, only the whole recognition is timed (for sizes whose full
    // resolution solve would take minutes: a 1M-vertex scan).
    let mut end_to_end_only = false;
    let mut cache: Option<PathBuf> = None;
    // With --morton, the test mesh is renumbered along a Z-order curve first.
    let mut morton = false;
    // With --heat-stages always, the end-to-end run takes the heat stages on every mesh (the
    // default, auto, runs them only where the faces leave surface open: on none of the test
    // meshes, whose end-to-end time is then the faces' alone).
    let mut heat_stages = shape_terra::params::HeatStages::Auto;
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < argv.len() {
        match argv[i].as_str() {
            "--sizes" => {
                i += 1;
                sizes = argv[i]
                    .split(',')
                    .map(|s| s.parse().expect("--sizes 5000,20000"))
                    .collect();
            }
            "--runs" => {
                i += 1;
                runs = argv[i].parse().expect("--runs N");
            }
            "--mesh" => {
                i += 1;
                mesh = PathBuf::from(&argv[i]);
            }
            "--accuracy" => accuracy = true,
            "--morton" => morton = true,
            "--cache" => {
                i += 1;
                cache = Some(PathBuf::from(&argv[i]));
            }
            "--end-to-end-only" => end_to_end_only = true,
            "--heat-stages" => {
                i += 1;
                heat_stages = match argv[i].as_str() {
                    "auto" => shape_terra::params::HeatStages::Auto,
                    "always" => shape_terra::params::HeatStages::Always,
                    "never" => shape_terra::params::HeatStages::Never,
                    other => panic!("--heat-stages auto|always|never, not {other}"),
                };
            }
            "--tol" => {
                i += 1;
                sp.tol = argv[i].parse().expect("--tol 1e-8");
            }
            "--block" => {
                i += 1;
                sp.block = argv[i].parse().expect("--block 16");
            }
            "--subspace" => {
                i += 1;
                sp.subspace = argv[i].parse().expect("--subspace 0");
            }
            _ => {} // cargo bench passes --bench
        }
        i += 1;
    }
    let part = shape_terra::read_mesh(&mesh).unwrap_or_else(|e| panic!("{e}"));
    let area: f64 = (0..part.n_faces())
        .map(|f| {
            let [a, b, c] = part.corners(f);
            let (u, v) = (sub(b, a), sub(c, a));
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
        })
        .sum();
    println!(
        "{} ({} vertices, area {area:.0} mm^2), K = 300, tol {:e}",
        mesh.display(),
        part.n_vertices(),
        sp.tol
    );
    println!(
        "  target  vertices run | operator_s  eigen_s  heat_s | stage1+2_s | eigen: factor solves Gram-Schmidt restarts (s), cycles, solves"
    );
    for &n in &sizes {
        // An equilateral mesh of edge h has about 4 A / (sqrt(3) h^2) triangles, half as many
        // vertices; the remesher's edges come out about 8% shorter than its target (measured:
        // 23.4k vertices for a 20k estimate), hence the factor.
        let h = 1.08 * (2.0 * area / (3f64.sqrt() * n as f64)).sqrt();
        let mut rp = RemeshParams::default();
        rp.target_edge = EdgeLength::Absolute(h);
        let stem = mesh
            .file_stem()
            .map_or("mesh".into(), |s| s.to_string_lossy());
        let fine = cached(cache.as_ref(), &format!("{stem}-{n}"), || {
            remesh(&part, &rp).expect("remesh").mesh
        });
        let fine = if morton { morton_ordered(&fine) } else { fine };
        let heat = |op: &Operator, s: &Spectrum| {
            retention(
                &op.mass,
                &s.values,
                s.vectors.as_ref(),
                &HeatParams::default(),
            )
            .expect("retention")
        };
        let reference = accuracy.then(|| {
            let op = Operator::new(&fine, &OperatorParams::default()).expect("operator");
            let mut tight = sp.clone();
            tight.tol = 1e-10;
            let s = smallest_eigenpairs(op.stiffness.as_ref(), &op.mass, &tight, &mut |_| true)
                .unwrap_or_else(|e| panic!("reference eigenpairs: {e}"));
            (heat(&op, &s), s.values)
        });
        for run in (0..runs).filter(|_| !end_to_end_only) {
            let t0 = Instant::now();
            let op = Operator::new(&fine, &OperatorParams::default()).expect("operator");
            let t1 = Instant::now();
            let s = smallest_eigenpairs(op.stiffness.as_ref(), &op.mass, &sp, &mut |_| true)
                .expect("eigenpairs");
            let t2 = Instant::now();
            let r = heat(&op, &s);
            let t3 = Instant::now();
            assert_eq!(r.level.len(), fine.n_vertices());
            if let Some((reference, ref_values)) = &reference {
                let (mut dv, mut dl, mut changed) = (0.0f64, 0.0f64, 0usize);
                for v in 0..r.level.len() {
                    let (a, b) = (r.value[v], reference.value[v]);
                    dv = dv.max((a - b).abs() / b.abs().max(1e-300));
                    let d = (r.level[v] - reference.level[v]).abs();
                    dl = dl.max(d);
                    changed += usize::from(d > 0.0);
                }
                let dlam = s
                    .values
                    .iter()
                    .zip(ref_values)
                    .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
                    .fold(0.0, f64::max);
                println!(
                    "    against tol 1e-10: max relative value change {dv:.1e}, level changed at \
                     {changed} of {} vertices (at most {dl:.4}), max eigenvalue change {dlam:.1e}",
                    r.level.len()
                );
            }
            let i = &s.info;
            println!(
                "  {n:>6} {:>9} {run:>3} | {:>10.3} {:>8.3} {:>7.3} | {:>10.3} | {:.3} {:.3} {:.3} {:.3}, {} {}",
                fine.n_vertices(),
                (t1 - t0).as_secs_f64(),
                (t2 - t1).as_secs_f64(),
                (t3 - t2).as_secs_f64(),
                (t3 - t0).as_secs_f64(),
                i.factor_seconds,
                i.solve_seconds,
                i.ortho_seconds,
                i.restart_seconds,
                i.iterations,
                i.solves
            );
        }
        // The whole recognition as `shape-terra recognize` runs it with the default
        // parameters (heat stages, where they run, on a proxy when the mesh is finer than
        // `proxy_vertices`), `heat_stages` as --heat-stages says.
        let mut params = Params::default();
        params.heat_stages = heat_stages;
        for run in 0..runs {
            let (t0, c0) = (Instant::now(), cpu_seconds());
            let r = recognize_with_signature(&fine, &params, &mut Silent).expect("recognize");
            let secs = t0.elapsed().as_secs_f64();
            let cpu = cpu_seconds() - c0;
            let heat_n: usize = r.signature.as_ref().map_or(0, |s| {
                s.components.iter().map(|c| c.heat_mesh.n_vertices()).sum()
            });
            println!(
                "  {n:>6} {:>9} {run:>3} | end to end (default method, heat_stages {heat_stages:?}): {secs:.3} s (cpu {cpu:.2} s), {} features, \
                 heat stages on {heat_n} vertices, peak resident {:.2} GiB (the process's so far: \
                 making or reading the test mesh and earlier sizes included)",
                fine.n_vertices(),
                r.report.features.len(),
                peak_resident_gib()
            );
            let stages: Vec<String> = r
                .report
                .timings_ms
                .iter()
                .map(|(k, ms)| format!("{k} {:.3}", *ms as f64 / 1000.0))
                .collect();
            println!("         stages (s): {}", stages.join(", "));
        }
    }
}
