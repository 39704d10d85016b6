//! The `shape-terra` binary, run as a user would: exact counts on hand-made meshes, the sphere's
//! analytic spectrum, the heat PLY, report-v1, and one clear line for every unusable input.

use crate::support::write_obj;
use shape_terra::mesh::primitives;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "shape-terra-cli-{}-{}-{name}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shape-terra"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts success and returns standard output.
fn ok(o: Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}, stderr: {}",
        o.status,
        stderr(&o)
    );
    stdout(&o)
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

/// A unit cube as OBJ: 8 vertices, 12 triangles, outward.
const CUBE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\n\
f 4 1 5\nf 4 5 8\n";

#[test]
fn info_counts_a_cube_exactly() {
    let dir = scratch("cube");
    let cube = dir.join("cube.obj");
    std::fs::write(&cube, CUBE_OBJ).unwrap();
    let text = ok(run(&["info", p(&cube)]));
    assert!(text.contains("vertices            8\n"), "{text}");
    assert!(text.contains("faces               12\n"), "{text}");
    assert!(text.contains("none: a clean closed manifold"), "{text}");
    let j = json(&ok(run(&["info", p(&cube), "--json", "-"])));
    for (k, v) in [
        ("vertices", 8),
        ("faces", 12),
        ("components", 1),
        ("boundary_edges", 0),
        ("non_manifold_edges", 0),
        ("degenerate_faces", 0),
        ("duplicate_faces", 0),
        ("unused_vertices", 0),
    ] {
        assert_eq!(j[k], v, "{k}");
    }
    assert_eq!(j["area"], 6.0);
    assert_eq!(j["bbox"]["min"], serde_json::json!([0.0, 0.0, 0.0]));
    assert_eq!(j["bbox"]["max"], serde_json::json!([1.0, 1.0, 1.0]));
    // 12 sides of length 1 and 6 face diagonals of length sqrt 2.
    let e = &j["edge_length"];
    assert_eq!(e["count"], 18);
    assert_eq!(e["min"], 1.0);
    assert_eq!(e["median"], 1.0);
    assert!((e["max"].as_f64().unwrap() - 2f64.sqrt()).abs() < 1e-15);
    let mean = (12.0 + 6.0 * 2f64.sqrt()) / 18.0;
    assert!((e["mean"].as_f64().unwrap() - mean).abs() < 1e-15);
    assert_eq!(j["warnings"], serde_json::json!([]));
    // --json FILE keeps the text on stdout and writes the same JSON to the file.
    let out = dir.join("info.json");
    let text = ok(run(&["info", p(&cube), "--json", p(&out)]));
    assert!(text.contains("vertices            8\n"));
    assert_eq!(json(&std::fs::read_to_string(&out).unwrap()), j);
}

#[test]
fn info_reports_every_finding_of_a_broken_off() {
    // Triangle A (0 1 2), a rotated duplicate of it, a separate triangle B (3 4 5), a
    // zero-area triangle (0 7 1) with vertex 7 on edge 0-1, and vertex 6 used by nothing.
    // Edge 0-1 is then on three triangles (non-manifold); 1-2 and 0-2 on two (A and its
    // copy); 0-7, 7-1 and B's three edges on one (5 boundary edges); two components.
    let off = "OFF\n8 4 0\n0 0 0\n1 0 0\n0 1 0\n5 0 0\n6 0 0\n5 1 0\n9 9 9\n0.5 0 0\n\
               3 0 1 2\n3 1 2 0\n3 3 4 5\n3 0 7 1\n";
    let dir = scratch("broken");
    let f = dir.join("broken.off");
    std::fs::write(&f, off).unwrap();
    let j = json(&ok(run(&["info", p(&f), "--json", "-"])));
    for (k, v) in [
        ("vertices", 8),
        ("faces", 4),
        ("components", 2),
        ("boundary_edges", 5),
        ("non_manifold_edges", 1),
        ("degenerate_faces", 1),
        ("duplicate_faces", 1),
        ("unused_vertices", 1),
    ] {
        assert_eq!(j[k], v, "{k}");
    }
    assert_eq!(j["warnings"].as_array().unwrap().len(), 6);
    let text = ok(run(&["info", p(&f)]));
    for what in [
        "1 degenerate (zero-area) triangles",
        "1 duplicate triangles",
        "1 non-manifold edges",
        "5 boundary edges",
        "1 unused vertices",
        "2 connected components",
    ] {
        assert!(text.contains(what), "missing {what:?} in\n{text}");
    }
}

/// The unit-area eigenvalue of the sphere's degree `l`: `l (l + 1) / r^2` with
/// `4 pi r^2 = 1`.
fn sphere_eigenvalue(l: usize) -> f64 {
    (l * (l + 1)) as f64 * 4.0 * PI
}

/// Eigenvalues 0..16 of `spectrum --k 16 --json -` on an icosphere of radius `r`, level
/// `level`, after checking the document's other fields.
fn sphere_spectrum(dir: &Path, r: f64, level: u32) -> Vec<f64> {
    let f = dir.join(format!("sphere-{r}-{level}.obj"));
    let mesh = primitives::icosphere(r, level);
    write_obj(&mesh, &f);
    let o = run(&[
        "spectrum",
        p(&f),
        "--paper-operator",
        "--k",
        "16",
        "--json",
        "-",
    ]);
    // No progress bar (stderr is not a terminal) and no warning.
    assert_eq!(stderr(&o), "");
    let j = json(&ok(o));
    assert_eq!(j["converged"], 16);
    assert_eq!(j["k"], 16);
    assert_eq!(j["vertices"], mesh.n_vertices());
    assert!((j["area"].as_f64().unwrap() - mesh.area()).abs() < 1e-9 * mesh.area());
    assert!(j["seconds"].as_f64().unwrap() >= 0.0);
    let v: Vec<f64> = j["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(v.len(), 16);
    assert!(v.windows(2).all(|w| w[0] <= w[1]), "not ascending: {v:?}");
    v
}

/// Relative errors of eigenvalues 1..16 against the sphere's degrees 1, 2, 3 (multiplicities
/// 3, 5, 7).
fn sphere_errors(v: &[f64]) -> Vec<(usize, f64)> {
    let mut out = Vec::new();
    let mut i = 1;
    for l in 1..=3 {
        for _ in 0..2 * l + 1 {
            out.push((l, (v[i] - sphere_eigenvalue(l)) / sphere_eigenvalue(l)));
            i += 1;
        }
    }
    out
}

#[test]
fn spectrum_of_an_icosphere_matches_the_analytic_sphere() {
    let dir = scratch("sphere");
    // 642 vertices (the dense path of the solver).
    let coarse = sphere_spectrum(&dir, 1.0, 3);
    assert!(coarse[0].abs() < 1e-8, "zero mode {}", coarse[0]);
    for (i, (l, rel)) in sphere_errors(&coarse).into_iter().enumerate() {
        // Measured: -0.5 %, -1.0 %, -2.1 % for l = 1, 2, 3 (the O(h^2 l^2) discretisation).
        assert!(
            rel.abs() < 0.01 * l as f64,
            "lambda_{} vs l = {l}: {rel:.4}",
            i + 1
        );
    }
    // Unit-area normalisation: the same sphere 25 times larger has the same eigenvalues.
    let large = sphere_spectrum(&dir, 25.0, 3);
    for (a, b) in coarse.iter().zip(&large).skip(1) {
        assert!((a - b).abs() < 1e-7 * a, "{a} vs {b}");
    }
    // 2562 vertices (the iterative path): halving the edge length cuts every error about
    // fourfold (second-order convergence); asserted at 2.5x.
    let fine = sphere_spectrum(&dir, 1.0, 4);
    assert!(fine[0].abs() < 1e-8, "zero mode {}", fine[0]);
    for ((l, e3), (_, e4)) in sphere_errors(&coarse).into_iter().zip(sphere_errors(&fine)) {
        assert!(e4.abs() < e3.abs() / 2.5, "l = {l}: {e3:.5} then {e4:.5}");
    }
}

/// A parsed binary little-endian PLY: property names of the vertex element and its rows.
struct Ply {
    vertex_props: Vec<(String, String)>,
    vertices: Vec<Vec<f64>>,
    faces: Vec<[i32; 3]>,
}

fn read_ply(path: &Path) -> Ply {
    let bytes = std::fs::read(path).unwrap();
    let end = b"end_header\n";
    let at = bytes
        .windows(end.len())
        .position(|w| w == end)
        .expect("a PLY header");
    let header = std::str::from_utf8(&bytes[..at]).unwrap();
    let mut lines = header.lines();
    assert_eq!(lines.next(), Some("ply"));
    assert_eq!(lines.next(), Some("format binary_little_endian 1.0"));
    let (mut n_v, mut n_f, mut props, mut element) = (0, 0, Vec::new(), "");
    for l in lines {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.as_slice() {
            ["element", "vertex", n] => (n_v, element) = (n.parse().unwrap(), "vertex"),
            ["element", "face", n] => (n_f, element) = (n.parse().unwrap(), "face"),
            ["property", "list", "uchar", "int", "vertex_indices"] => assert_eq!(element, "face"),
            ["property", ty, name] if element == "vertex" => {
                props.push((ty.to_string(), name.to_string()))
            }
            ["comment", ..] => {}
            other => panic!("unexpected header line {other:?}"),
        }
    }
    let mut data = &bytes[at + end.len()..];
    let mut take = |n: usize| {
        let (a, b) = data.split_at(n);
        data = b;
        a.to_vec()
    };
    let mut vertices = Vec::new();
    for _ in 0..n_v {
        let row = props
            .iter()
            .map(|(ty, _)| match ty.as_str() {
                "float" => f32::from_le_bytes(take(4).try_into().unwrap()) as f64,
                "uchar" => take(1)[0] as f64,
                t => panic!("type {t}"),
            })
            .collect();
        vertices.push(row);
    }
    let mut faces = Vec::new();
    for _ in 0..n_f {
        assert_eq!(take(1)[0], 3);
        let mut t = [0; 3];
        for c in &mut t {
            *c = i32::from_le_bytes(take(4).try_into().unwrap());
        }
        faces.push(t);
    }
    assert!(data.is_empty(), "{} trailing bytes", data.len());
    Ply {
        vertex_props: props,
        vertices,
        faces,
    }
}

impl Ply {
    fn column(&self, name: &str) -> Vec<f64> {
        let i = self
            .vertex_props
            .iter()
            .position(|(_, n)| n == name)
            .unwrap_or_else(|| panic!("no property {name}"));
        self.vertices.iter().map(|r| r[i]).collect()
    }
}

#[test]
fn heat_writes_a_ply_with_the_retention_of_every_vertex() {
    let dir = scratch("heat");
    let mesh = primitives::icosphere(10.0, 2);
    let f = dir.join("sphere.obj");
    write_obj(&mesh, &f);
    let out = dir.join("heat.ply");
    let npy = dir.join("record.npy");
    // The icosphere as given (`--refine never`): its 162 vertices are the operator's.
    let args = [
        "--t-min", "0.02", "--t-max", "0.5", "--t-step", "0.01", "--refine", "never",
    ];
    let o = run(&[
        &["heat", p(&f), "--out", p(&out), "--npy", p(&npy)],
        &args[..],
    ]
    .concat());
    let err = stderr(&o);
    ok(o);
    // 162 vertices, so all 162 pairs: 4 ln 10 / lambda_162 is about 0.01, below t_min.
    assert!(!err.contains("warning"), "{err}");
    let ply = read_ply(&out);
    let names: Vec<&str> = ply.vertex_props.iter().map(|(_, n)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "x",
            "y",
            "z",
            "retention_level",
            "retention_value",
            "quality"
        ]
    );
    assert_eq!(ply.vertices.len(), mesh.n_vertices());
    assert_eq!(ply.faces.len(), mesh.n_faces());
    for (t, u) in ply.faces.iter().zip(&mesh.triangles) {
        assert_eq!(t.map(|i| i as u32), *u);
    }
    for (row, v) in ply.vertices.iter().zip(&mesh.positions) {
        for k in 0..3 {
            assert!((row[k] - v[k]).abs() < 1e-5 * 10.0);
        }
    }
    let level = ply.column("retention_level");
    let value = ply.column("retention_value");
    assert_eq!(level, ply.column("quality"));
    // Levels are grid indices t_i / tau with t_i in [t_min, t_max]; values positive, finite.
    for (&l, &v) in level.iter().zip(&value) {
        assert!((2.0 - 1e-4..=50.0 + 1e-4).contains(&l), "level {l}");
        assert!(
            (l - l.round()).abs() < 1e-4,
            "level {l} is not a grid index"
        );
        assert!(v.is_finite() && v > 0.0, "value {v}");
    }
    // The icosphere's 12 valence-5 vertices are alike, and so are their retentions.
    let five: Vec<usize> = (0..12).collect();
    for &i in &five {
        assert!((value[i] - value[0]).abs() < 1e-4 * value[0]);
        assert_eq!(level[i], level[0]);
    }
    // The same numbers as the library's own stages on the same mesh (the defaults of `heat`:
    // intrinsic Delaunay operator, mixed Voronoi mass, all 162 pairs, mean cell).
    let mut op_params = shape_terra::laplacian::OperatorParams::default();
    op_params.intrinsic_delaunay = true;
    let op = shape_terra::laplacian::Operator::new(&mesh, &op_params).unwrap();
    let mut sp = shape_terra::spectrum::SpectrumParams::default();
    sp.k = 300;
    sp.seed = shape_terra::Params::default().spectrum.seed;
    let s = shape_terra::spectrum::smallest_eigenpairs(
        op.stiffness.as_ref(),
        &op.mass,
        &sp,
        &mut |_| true,
    )
    .unwrap();
    let mut hp = shape_terra::heat::HeatParams::default();
    (hp.t_min, hp.t_max, hp.t_step) = (0.02, 0.5, 0.01);
    let r = shape_terra::heat::retention(&op.mass, &s.values, s.vectors.as_ref(), &hp).unwrap();
    for i in 0..mesh.n_vertices() {
        assert_eq!(level[i], r.level[i] as f32 as f64, "level of vertex {i}");
        assert!(
            (value[i] - r.value[i]).abs() <= 1e-6 * r.value[i],
            "value of vertex {i}"
        );
    }
    // --quality value copies the value instead.
    let o = run(&[
        &["heat", p(&f), "--out", p(&out), "--quality", "value"],
        &args[..],
    ]
    .concat());
    ok(o);
    let again = read_ply(&out);
    assert_eq!(again.column("quality"), value);
    assert_eq!(again.column("retention_level"), level);

    // The record: float32, 162 rows, 49 times.
    let rec = std::fs::read(&npy).unwrap();
    assert_eq!(&rec[..8], b"\x93NUMPY\x01\x00");
    let hl = u16::from_le_bytes([rec[8], rec[9]]) as usize;
    let header = std::str::from_utf8(&rec[10..10 + hl]).unwrap();
    assert!(header.contains("'shape': (162, 49)"), "{header}");
    assert_eq!(rec.len(), 10 + hl + 4 * 162 * 49);

    // Few eigenpairs and an early t_min: the truncation is announced.
    let o = run(&[
        "heat",
        p(&f),
        "--out",
        p(&out),
        "--k",
        "10",
        "--t-min",
        "0.001",
        "--refine",
        "never",
    ]);
    let err = stderr(&o);
    ok(o);
    assert!(err.contains("warning: t_min 0.001 is below"), "{err}");
}

/// Runs a command that must fail; returns its single stderr line.
fn fails(args: &[&str]) -> String {
    let o = run(args);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "not one line: {err:?}");
    assert!(err.starts_with("shape-terra: error: "), "{err}");
    err
}

#[test]
fn unusable_input_fails_with_one_line_naming_the_file() {
    let dir = scratch("errors");
    let missing = dir.join("missing.obj");
    let empty = dir.join("empty.stl");
    std::fs::write(&empty, "").unwrap();
    let truncated = dir.join("truncated.off");
    std::fs::write(&truncated, "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n").unwrap();
    let garbage = dir.join("garbage.xyz");
    std::fs::write(&garbage, "hello there\n").unwrap();
    let bad_obj = dir.join("bad.obj");
    std::fs::write(&bad_obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap();
    let out = dir.join("out.ply");
    for sub in [
        vec!["info"],
        vec!["spectrum", "--k", "3"],
        vec!["heat", "--out", p(&out)],
        vec!["recognize", "--json", "-"],
    ] {
        for f in [&missing, &empty, &truncated, &garbage, &bad_obj] {
            let err = fails(&[&sub[..], &[p(f)]].concat());
            assert!(err.contains(p(f)), "{err}");
        }
        assert!(!out.exists(), "an output was written for a failed input");
    }
    let err = fails(&["info", p(&missing)]);
    assert!(err.contains("No such file"), "{err}");
    let err = fails(&["info", p(&empty)]);
    assert!(err.contains("empty"), "{err}");
    let err = fails(&["info", p(&truncated)]);
    assert!(err.contains("line"), "{err}");
    let err = fails(&["info", p(&garbage)]);
    assert!(err.contains("format"), "{err}");
    let err = fails(&["info", p(&bad_obj)]);
    assert!(err.contains("line 4") || err.contains('7'), "{err}");
}

#[test]
fn the_input_is_never_overwritten() {
    let dir = scratch("overwrite");
    let cube = dir.join("cube.obj");
    std::fs::write(&cube, CUBE_OBJ).unwrap();
    let other_spelling = dir.join(".").join("cube.obj");
    for args in [
        vec!["heat", p(&cube), "--out", p(&cube)],
        vec!["heat", p(&cube), "--out", p(&other_spelling)],
        vec!["heat", p(&cube), "--out", "x.ply", "--npy", p(&cube)],
        vec!["info", p(&cube), "--json", p(&other_spelling)],
        vec!["spectrum", p(&cube), "--json", p(&cube)],
        vec!["recognize", p(&cube), "--json", p(&cube)],
        vec!["recognize", p(&cube), "--json", "-", "--colored", p(&cube)],
    ] {
        let err = fails(&args);
        assert!(err.contains("refusing to overwrite"), "{err}");
        assert_eq!(std::fs::read_to_string(&cube).unwrap(), CUBE_OBJ);
    }
    assert!(!Path::new("x.ply").exists());
}

#[test]
fn recognize_writes_report_v1_covering_every_vertex() {
    let dir = scratch("recognize");
    let mesh = primitives::icosphere(20.0, 2);
    let f = dir.join("sphere.obj");
    write_obj(&mesh, &f);
    let colored = dir.join("colored.ply");
    let args = [
        "recognize",
        p(&f),
        "--json",
        "-",
        "--colored",
        p(&colored),
        "--eigenpairs",
        "40",
        "--refine",
        "never",
    ];
    let j = json(&ok(run(&args)));
    assert_eq!(j["schema"], "shape-terra/report/v1");
    assert_eq!(j["input"]["path"], p(&f));
    assert_eq!(j["input"]["vertices"], mesh.n_vertices());
    assert_eq!(j["input"]["faces"], mesh.n_faces());
    assert_eq!(j["params"]["eigenpairs"], 40);
    assert_eq!(j["params"]["refine"], "never");
    assert!(j["timings_ms"]["read"].is_u64());
    // Every vertex is in exactly one place: a feature or the leftover.
    let mut owner = vec![0usize; mesh.n_vertices()];
    let ids = |v: &serde_json::Value| -> Vec<usize> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap() as usize)
            .collect()
    };
    let features = j["features"].as_array().unwrap();
    for feat in features {
        for v in ids(&feat["vertices"]) {
            owner[v] += 1;
        }
    }
    let leftover = ids(&j["leftover"]);
    assert!(
        leftover.windows(2).all(|w| w[0] < w[1]),
        "leftover not ascending"
    );
    for &v in &leftover {
        owner[v] += 1;
    }
    assert!(
        owner.iter().all(|&c| c == 1),
        "a vertex is not covered once"
    );
    // The report parses as the library's own type.
    let report: shape_terra::Report = serde_json::from_value(j.clone()).unwrap();
    assert_eq!(report.leftover.len(), leftover.len());
    // The coloured mesh: leftover grey, feature vertices coloured, `feature` their id.
    let ply = read_ply(&colored);
    assert_eq!(ply.vertices.len(), mesh.n_vertices());
    let (r, g, b, id) = (
        ply.column("red"),
        ply.column("green"),
        ply.column("blue"),
        ply.column("feature"),
    );
    for &v in &leftover {
        assert_eq!((r[v], g[v], b[v], id[v]), (170.0, 170.0, 170.0, -1.0));
    }
    for feat in features {
        for v in ids(&feat["vertices"]) {
            assert_ne!((r[v], g[v], b[v]), (170.0, 170.0, 170.0));
        }
    }
    // To a file: the same report (timings aside).
    let out = dir.join("report.json");
    let mut file_args = args.to_vec();
    file_args[3] = p(&out);
    ok(run(&file_args));
    let mut a = json(&std::fs::read_to_string(&out).unwrap());
    let mut b = j.clone();
    a["timings_ms"] = serde_json::Value::Null;
    b["timings_ms"] = serde_json::Value::Null;
    assert_eq!(a, b);
}

#[test]
fn recognize_checks_its_region_and_parameters() {
    let dir = scratch("region");
    let cube = dir.join("cube.obj");
    std::fs::write(&cube, CUBE_OBJ).unwrap();
    let region = dir.join("region.txt");
    std::fs::write(&region, "0 1 2\n3 x\n").unwrap();
    let base = ["recognize", p(&cube), "--json", "-", "--region"];
    let err = fails(&[&base[..], &[p(&region)]].concat());
    assert!(err.contains(p(&region)) && err.contains("line 2"), "{err}");
    std::fs::write(&region, "0 1 2 # a comment\n 8\n").unwrap();
    let err = fails(&[&base[..], &[p(&region)]].concat());
    assert!(err.contains("vertex 8"), "{err}");
    std::fs::write(&region, "0 1 2 # a comment\n 7\n").unwrap();
    let j = json(&ok(run(&[&base[..], &[p(&region)]].concat())));
    assert_eq!(j["params"]["region_vertices"], 4);
    let err = fails(&["recognize", p(&cube), "--json", "-", "--similarity", "1.5"]);
    assert!(err.contains("similarity"), "{err}");
    let err = fails(&["recognize", p(&cube), "--json", "-", "--t-min", "2"]);
    assert!(err.contains("t_min"), "{err}");
}

#[test]
fn help_shows_the_defaults_of_the_parameters() {
    let help = ok(run(&["recognize", "--help"]));
    for d in [
        "[default: 300]",
        "[default: 0.001]",
        "[default: 0.85]",
        "[default: 4]",
        "[default: auto]",
        "[default: 0.7,0.75,0.8,0.85,0.9,0.95]",
        "[default: 24301]",
    ] {
        assert!(help.contains(d), "missing {d} in\n{help}");
    }
}

#[test]
fn weld_merges_vertices_within_the_tolerance_only() {
    let dir = scratch("weld");
    let path = dir.join("soup.obj");
    // Two triangles of a unit square whose shared corners differ by 1e-7.
    std::fs::write(
        &path,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1.0000001 0 0\nv 1 1 0\nv 0 1.0000001 0\nf 1 2 3\nf 4 5 6\n",
    )
    .unwrap();
    let count = |extra: &[&str]| {
        let mut args = extra.to_vec();
        args.extend(["info", p(&path), "--json", "-"]);
        json(&ok(run(&args)))["vertices"].as_u64().unwrap()
    };
    assert_eq!(count(&[]), 6);
    assert_eq!(count(&["--weld", "1e-6"]), 4);
    assert_eq!(count(&["--weld", "1e-8"]), 6);
    let o = run(&["--weld=-1", "info", p(&path)]);
    assert!(!o.status.success());
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
}

/// `recognize --heat`, `heat` and `spectrum` show one heat signature, the library's
/// `heat_signature`: on a raw CAD tessellation (refined before the heat stages, with intrinsic
/// Delaunay flips) the three agree with each other and with the library called directly.
#[test]
fn recognize_heat_and_spectrum_show_the_same_signature_on_a_raw_part() {
    use shape_terra::pipeline::{Upto, heat_signature, working_mesh};
    let dir = scratch("one-signature");
    let part = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fixtures/block_top/boss_circle.raw.ply"
    );
    let mesh = shape_terra::read_mesh(Path::new(part)).unwrap();
    let mut params = shape_terra::Params::default();
    params.spectrum.k = 60;
    let work = working_mesh(&mesh, None).unwrap();
    let lib = heat_signature(
        &work,
        &params,
        Upto::Retention,
        &mut shape_terra::pipeline::Silent,
    )
    .unwrap();
    assert_eq!(lib.components.len(), 1);
    let c = &lib.components[0];
    // The raw tessellation is refined: the heat runs on more vertices than the part has.
    assert!(c.refined && c.heat_mesh.n_vertices() > mesh.n_vertices());
    let (level, value) = lib.per_working_vertex(work.mesh.n_vertices());

    let from_recognize = dir.join("recognize-heat.ply");
    let from_heat = dir.join("heat.ply");
    let j = json(&ok(run(&[
        "recognize",
        part,
        "--json",
        "-",
        "--k",
        "60",
        "--heat",
        p(&from_recognize),
    ])));
    assert!(j["timings_ms"]["refine"].is_u64(), "{}", j["timings_ms"]);
    ok(run(&["heat", part, "--k", "60", "--out", p(&from_heat)]));
    let a = read_ply(&from_recognize);
    let b = read_ply(&from_heat);
    for ply in [&a, &b] {
        let (l, v) = (ply.column("retention_level"), ply.column("retention_value"));
        assert_eq!(l.len(), mesh.n_vertices());
        for (w, &i) in work.to_input.iter().enumerate() {
            let i = i as usize;
            assert_eq!(l[i], level[w] as f32 as f64, "level of vertex {i}");
            assert!(
                (v[i] - value[w]).abs() <= 1e-6 * value[w].abs(),
                "value of vertex {i}: {} against {}",
                v[i],
                value[w]
            );
        }
    }
    let s = json(&ok(run(&["spectrum", part, "--k", "60", "--json", "-"])));
    assert_eq!(s["refined"], true);
    assert_eq!(s["vertices"], c.heat_mesh.n_vertices());
    assert_eq!(s["params"]["intrinsic_delaunay"], true);
    let ev: Vec<f64> = s["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(ev.len(), c.spectrum.values.len());
    for (x, y) in ev.iter().zip(&c.spectrum.values) {
        assert!((x - y).abs() <= 1e-9 * y.abs().max(1.0), "{x} against {y}");
    }
    // The paper's plain operator is another operator: on the mesh as given.
    let plain = json(&ok(run(&[
        "spectrum",
        part,
        "--k",
        "8",
        "--paper-operator",
        "--json",
        "-",
    ])));
    assert_eq!(plain["refined"], false);
    assert_eq!(plain["vertices"], work.mesh.n_vertices());
}
