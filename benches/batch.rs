//! Throughput of `shape-terra batch` with `--jobs 1` and `--jobs 2` on a folder of fixture
//! meshes (the uniform2, raw and noisy variants of every family, the first `--count` of them,
//! 100 by default), and of one `shape-terra recognize` process per part, one at a time (the
//! baseline the issue names). Prints parts per second and the ratios.
//!
//! `cargo bench --bench batch [-- --count N] [--skip-heat] [--no-processes]`

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let count = args
        .iter()
        .position(|a| a == "--count")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(100usize);
    let skip_heat = args.iter().any(|a| a == "--skip-heat");
    let processes = !args.iter().any(|a| a == "--no-processes");
    let bin = env!("CARGO_BIN_EXE_shape-terra");
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    let dir = std::env::temp_dir().join(format!("shape-terra-bench-batch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let folder = dir.join("parts");
    std::fs::create_dir_all(&folder).unwrap();
    let mut families: Vec<PathBuf> = std::fs::read_dir(&fixtures)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    families.sort();
    let mut meshes = Vec::new();
    for variant in ["uniform2", "raw", "noisy"] {
        for fam in &families {
            let mut names: Vec<PathBuf> = std::fs::read_dir(fam)
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| {
                    p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.ends_with(&format!(".{variant}.ply")))
                })
                .collect();
            names.sort();
            meshes.extend(names);
        }
    }
    meshes.truncate(count);
    for m in &meshes {
        let fam = m.parent().unwrap().file_name().unwrap();
        let name = format!(
            "{}-{}",
            fam.to_str().unwrap(),
            m.file_name().unwrap().to_str().unwrap()
        );
        std::os::unix::fs::symlink(m, folder.join(name)).unwrap();
    }
    let n = meshes.len();
    let mode = if skip_heat { " --skip-heat" } else { "" };
    println!(
        "{n} meshes (uniform2, raw, noisy fixtures){mode}, {} cores",
        std::thread::available_parallelism()
            .map(|c| c.get())
            .unwrap_or(1)
    );

    let batch = |jobs: usize| {
        let db = dir.join(format!("jobs{jobs}.sqlite"));
        let mut cmd = Command::new(bin);
        cmd.args(["--quiet", "batch"])
            .arg(&folder)
            .arg("--db")
            .arg(&db);
        cmd.args(["--jobs", &jobs.to_string()]);
        if skip_heat {
            cmd.arg("--skip-heat");
        }
        let t = Instant::now();
        let status = cmd.stdout(Stdio::null()).status().unwrap();
        assert!(status.success());
        let s = t.elapsed().as_secs_f64();
        println!(
            "batch --jobs {jobs}: {s:7.2} s, {:6.2} parts/s",
            n as f64 / s
        );
        s
    };
    let one = batch(1);
    let two = batch(2);
    println!("--jobs 2 / --jobs 1 throughput: {:.2}x", one / two);
    if processes {
        let t = Instant::now();
        for m in &meshes {
            let mut cmd = Command::new(bin);
            cmd.args(["--quiet", "recognize"])
                .arg(m)
                .args(["--json"])
                .arg(dir.join("r.json"));
            if skip_heat {
                cmd.arg("--skip-heat");
            }
            assert!(cmd.stdout(Stdio::null()).status().unwrap().success());
        }
        let s = t.elapsed().as_secs_f64();
        println!(
            "one recognize process at a time: {s:7.2} s, {:6.2} parts/s",
            n as f64 / s
        );
        println!("--jobs 2 / one process at a time: {:.2}x", s / two);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
