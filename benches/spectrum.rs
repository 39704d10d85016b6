//! Prints how long the 300 smallest eigenpairs take with this crate and with SciPy (ARPACK
//! shift-invert, `scripts/bench_scipy.py`) on the same matrices, in the same run: tori of about
//! 5k, 20k and 80k vertices (`primitives::torus(3, 1, 2 m, m)`), their times, the ratio, the
//! peak memory of each (VmHWM of a fresh child process) and how far the two spectra agree.
//!
//! ```text
//! cargo bench --bench spectrum                       # 5k, 20k, 80k, K = 300, 1 run each
//! cargo bench --bench spectrum -- --sizes 20000 --runs 3 --k 300 --no-scipy --block 16
//! ```
//!
//! SciPy must be importable by `python3` (`pip install scipy`); without it, or with
//! `--no-scipy`, only this crate is timed. `--sphere` prints the accuracy against the analytic
//! sphere spectrum instead (icospheres of levels 3 to 5).

use shape_terra::laplacian::{Operator, OperatorParams};
use shape_terra::mesh::primitives;
use shape_terra::spectrum::{SpectrumParams, smallest_eigenpairs};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The torus of about `n` vertices: `2 m x m` with `m = sqrt(n / 2)`.
fn torus_operator(n: usize) -> Operator {
    let m = ((n as f64 / 2.0).sqrt().round() as usize).max(3);
    let mesh = primitives::torus(3.0, 1.0, 2 * m, m);
    Operator::new(&mesh, &OperatorParams::default()).expect("torus operator")
}

/// `key=value` pairs of a figures line.
fn field(line: &str, key: &str) -> Option<f64> {
    line.split_whitespace()
        .find_map(|kv| kv.strip_prefix(key)?.strip_prefix('=')?.parse().ok())
}

/// Peak resident memory of this process, MiB (`VmHWM` of /proc/self/status).
fn peak_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn write_mtx(dir: &Path, op: &Operator) -> std::io::Result<()> {
    let w = op.stiffness.as_ref();
    let n = op.mass.len();
    let mut entries = Vec::new();
    for j in 0..n {
        let range = w.col_range(j);
        for (&i, &v) in w.row_idx()[range.clone()].iter().zip(&w.val()[range]) {
            if i >= j {
                entries.push((i, j, v));
            }
        }
    }
    let mut f = std::io::BufWriter::new(std::fs::File::create(dir.join("W.mtx"))?);
    writeln!(f, "%%MatrixMarket matrix coordinate real symmetric")?;
    writeln!(f, "{n} {n} {}", entries.len())?;
    for (i, j, v) in entries {
        writeln!(f, "{} {} {:e}", i + 1, j + 1, v)?;
    }
    let mut f = std::io::BufWriter::new(std::fs::File::create(dir.join("M.mtx"))?);
    writeln!(f, "%%MatrixMarket matrix coordinate real symmetric")?;
    writeln!(f, "{n} {n} {n}")?;
    for (i, m) in op.mass.iter().enumerate() {
        writeln!(f, "{} {} {:e}", i + 1, i + 1, m)?;
    }
    Ok(())
}

struct Args {
    sizes: Vec<usize>,
    k: usize,
    runs: usize,
    scipy: bool,
    block: usize,
    subspace: usize,
    threads: usize,
    child: Option<(usize, PathBuf)>,
    sphere: bool,
}

fn parse_args() -> Args {
    let mut a = Args {
        sizes: vec![5000, 20000, 80000],
        k: 300,
        runs: 1,
        scipy: true,
        block: SpectrumParams::default().block,
        subspace: 0,
        threads: 0,
        child: None,
        sphere: false,
    };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    let num = |i: usize| -> usize {
        argv.get(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("a number after {}", argv[i - 1]))
    };
    while i < argv.len() {
        match argv[i].as_str() {
            "--sizes" => {
                i += 1;
                a.sizes = argv[i]
                    .split(',')
                    .map(|s| s.parse().expect("--sizes 5000,20000"))
                    .collect();
            }
            "--k" => {
                i += 1;
                a.k = num(i);
            }
            "--runs" => {
                i += 1;
                a.runs = num(i);
            }
            "--block" => {
                i += 1;
                a.block = num(i);
            }
            "--subspace" => {
                i += 1;
                a.subspace = num(i);
            }
            "--threads" => {
                i += 1;
                a.threads = num(i);
            }
            "--no-scipy" => a.scipy = false,
            "--sphere" => a.sphere = true,
            "--child" => {
                a.child = Some((num(i + 1), PathBuf::from(&argv[i + 2])));
                i += 2;
            }
            _ => {} // cargo bench passes --bench
        }
        i += 1;
    }
    a
}

/// Child mode: build the operator, solve, print one figures line, write the eigenvalues.
fn child(a: &Args, n: usize, out: &Path) {
    let op = torus_operator(n);
    let mut p = SpectrumParams::default();
    p.k = a.k;
    p.block = a.block;
    p.subspace = a.subspace;
    p.threads = a.threads;
    let t0 = Instant::now();
    let s = smallest_eigenpairs(op.stiffness.as_ref(), &op.mass, &p, &mut |_| true)
        .expect("eigensolver");
    let seconds = t0.elapsed().as_secs_f64();
    let values: String = s.values.iter().map(|v| format!("{v:e}\n")).collect();
    std::fs::write(out, values).expect("write eigenvalues");
    let i = &s.info;
    println!(
        "seconds={seconds:.4} peak_mib={:.1} iterations={} solves={} factorizations={} \
         converged={} max_residual={:.3e} factor_s={:.3} solve_s={:.3} ortho_s={:.3} restart_s={:.3} subspace={}",
        peak_mib(),
        i.iterations,
        i.solves,
        i.factorizations,
        s.converged,
        i.max_residual,
        i.factor_seconds,
        i.solve_seconds,
        i.ortho_seconds,
        i.restart_seconds,
        i.subspace
    );
}

/// `--sphere`: the K smallest eigenvalues of icospheres of levels 3 to 5 against the sphere's
/// `4 pi l (l + 1)` (unit area, multiplicity `2 l + 1`), max relative error over groups of `l`.
fn sphere_accuracy(a: &Args) {
    println!(
        "icosphere vs analytic sphere spectrum (unit area), K = {}",
        a.k
    );
    for level in 3..=5 {
        let mesh = primitives::icosphere(1.0, level);
        let op = Operator::new(&mesh, &OperatorParams::default()).expect("sphere operator");
        let mut p = SpectrumParams::default();
        p.k = a.k;
        p.block = a.block;
        let t0 = Instant::now();
        let s = smallest_eigenpairs(op.stiffness.as_ref(), &op.mass, &p, &mut |_| true)
            .expect("eigensolver");
        let secs = t0.elapsed().as_secs_f64();
        let mut line = format!(
            "level {level} n = {:>6} ({:.2} s, {}, max resid {:.1e}): max rel error",
            op.mass.len(),
            secs,
            if s.info.dense { "dense" } else { "sparse" },
            s.info.max_residual
        );
        let (mut start, mut l) = (0usize, 0usize);
        let mut worst_all = 0.0f64;
        while start < s.values.len() {
            let end = (start + 2 * l + 1).min(s.values.len());
            let exact = 4.0 * std::f64::consts::PI * (l * (l + 1)) as f64;
            let worst = s.values[start..end]
                .iter()
                .map(|v| {
                    if l == 0 {
                        v.abs()
                    } else {
                        (v - exact).abs() / exact
                    }
                })
                .fold(0.0, f64::max);
            worst_all = worst_all.max(if l == 0 { 0.0 } else { worst });
            if [1, 2, 5, 10, 16].contains(&l) && end == start + 2 * l + 1 {
                line += &format!("  l={l}: {worst:.2e}");
            }
            start = end;
            l += 1;
        }
        println!("{line}  all: {worst_all:.2e}");
    }
}

fn read_values(path: &Path) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| l.trim().parse().ok())
        .collect()
}

fn main() {
    let a = parse_args();
    if let Some((n, out)) = &a.child {
        child(&a, *n, out);
        return;
    }
    if a.sphere {
        sphere_accuracy(&a);
        return;
    }
    let exe = std::env::current_exe().expect("own path");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/bench_scipy.py");
    let root =
        std::env::temp_dir().join(format!("shape-terra-bench-spectrum-{}", std::process::id()));
    println!(
        "K = {}, block = {}, threads = {} (0 = all), torus(3, 1, 2m, m), sigma = -1 at unit area",
        a.k, a.block, a.threads
    );
    println!(
        "{:>7} {:>3} | {:>8} {:>8} {:>5} {:>6} {:>4} {:>9} | {:>8} {:>8} {:>9} | {:>6} {:>9}",
        "n",
        "run",
        "ours_s",
        "ours_MiB",
        "iter",
        "solves",
        "fact",
        "resid",
        "scipy_s",
        "scipy_MiB",
        "resid",
        "ratio",
        "max_dlam"
    );
    for &size in &a.sizes {
        let op = torus_operator(size);
        let n = op.mass.len();
        let dir = root.join(n.to_string());
        std::fs::create_dir_all(&dir).expect("temp dir");
        if a.scipy {
            write_mtx(&dir, &op).expect("write MatrixMarket");
        }
        for run in 0..a.runs {
            let ours_out = dir.join("ours_values.txt");
            let mut cmd = Command::new(&exe);
            cmd.args(["--child", &size.to_string(), ours_out.to_str().unwrap()])
                .args(["--k", &a.k.to_string(), "--block", &a.block.to_string()])
                .args(["--subspace", &a.subspace.to_string()])
                .args(["--threads", &a.threads.to_string()]);
            let ours = cmd.output().expect("run child");
            let ours_line = String::from_utf8_lossy(&ours.stdout).to_string();
            if !ours.status.success() {
                eprintln!(
                    "our solver failed: {}",
                    String::from_utf8_lossy(&ours.stderr)
                );
                continue;
            }
            let (mut scipy_line, mut dlam) = (String::new(), f64::NAN);
            if a.scipy {
                let out = Command::new("python3")
                    .arg(&script)
                    .arg(&dir)
                    .arg(a.k.to_string())
                    .arg("-1.0")
                    .output();
                match out {
                    Ok(o) if o.status.success() => {
                        scipy_line = String::from_utf8_lossy(&o.stdout).to_string();
                        let (x, y) = (
                            read_values(&ours_out),
                            read_values(&dir.join("scipy_values.txt")),
                        );
                        dlam = x
                            .iter()
                            .zip(&y)
                            .map(|(p, q)| (p - q).abs() / (q.abs() + 1.0))
                            .fold(0.0, f64::max);
                    }
                    Ok(o) => eprintln!("scipy failed: {}", String::from_utf8_lossy(&o.stderr)),
                    Err(e) => eprintln!("cannot run python3: {e}"),
                }
            }
            let g = |l: &str, k: &str| field(l, k).unwrap_or(f64::NAN);
            let (ot, st) = (g(&ours_line, "seconds"), g(&scipy_line, "seconds"));
            println!(
                "{:>7} {:>3} | {:>8.2} {:>8.0} {:>5} {:>6} {:>4} {:>9.1e} | {:>8.2} {:>8.0} {:>9.1e} | {:>6.2} {:>9.1e}",
                n,
                run,
                ot,
                g(&ours_line, "peak_mib"),
                g(&ours_line, "iterations"),
                g(&ours_line, "solves"),
                g(&ours_line, "factorizations"),
                g(&ours_line, "max_residual"),
                st,
                g(&scipy_line, "peak_mib"),
                g(&scipy_line, "max_residual"),
                st / ot,
                dlam
            );
            println!(
                "        ours: factor {:.3} s, solves {:.3} s, Gram-Schmidt {:.3} s, Rayleigh-Ritz/restarts {:.3} s, subspace {}",
                g(&ours_line, "factor_s"),
                g(&ours_line, "solve_s"),
                g(&ours_line, "ortho_s"),
                g(&ours_line, "restart_s"),
                g(&ours_line, "subspace")
            );
        }
    }
    let _ = std::fs::remove_dir_all(&root);
}
