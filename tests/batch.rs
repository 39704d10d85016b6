//! `shape-terra batch`, `find` and `similar` run as a user would, on the fixtures: the index
//! against the fixtures' truth, failures as rows, reruns that skip, a `kill -9` at several
//! points then a rerun giving the same index as an uninterrupted run, and a part's rotated and
//! remeshed copies ranked first.

use rusqlite::{Connection, OpenFlags};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "shape-terra-batch-{}-{}-{name}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shape-terra"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

fn ok(o: Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}, stderr: {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The sharp families, where recognition is exact on the raw and 2 mm meshes (README).
const SHARP: [&str; 7] = [
    "block_top",
    "disk_top",
    "multi_face",
    "through",
    "nested",
    "combo",
    "rotated",
];

/// Links the `variants` meshes of `families` into `dir/<family>/` (symbolic links: the batch
/// follows links to files). Returns the relative paths linked, sorted.
fn link_fixtures(dir: &Path, families: &[&str], variants: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    for fam in families {
        std::fs::create_dir_all(dir.join(fam)).unwrap();
        let mut names: Vec<_> = std::fs::read_dir(fixtures().join(fam))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| {
                !n.ends_with(".json") && variants.iter().any(|v| n.contains(&format!(".{v}.")))
            })
            .collect();
        names.sort();
        for n in names {
            std::os::unix::fs::symlink(fixtures().join(fam).join(&n), dir.join(fam).join(&n))
                .unwrap();
            out.push(format!("{fam}/{n}"));
        }
    }
    out
}

fn truth_of(mesh_rel: &str) -> serde_json::Value {
    let stem = mesh_rel.rsplit_once('.').unwrap().0;
    let text = std::fs::read_to_string(fixtures().join(format!("{stem}.truth.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn open(db: &Path) -> Connection {
    Connection::open_with_flags(db, OpenFlags::SQLITE_OPEN_READ_ONLY).unwrap()
}

fn count(db: &Path, sql: &str) -> i64 {
    open(db).query_row(sql, [], |r| r.get(0)).unwrap()
}

/// Every part row and every feature row, keyed by path (ids differ between runs whose jobs
/// finished in another order), without what measures time (`seconds`, `timings_ms`).
type Dump = (
    BTreeMap<String, Vec<String>>,
    BTreeMap<(String, i64), Vec<String>>,
);

fn dump(db: &Path) -> Dump {
    let conn = open(db);
    let mut parts = BTreeMap::new();
    let mut stmt = conn
        .prepare(
            "SELECT path, sha256, status, error, vertices, faces, units, features, report FROM parts",
        )
        .unwrap();
    let mut rows = stmt.query([]).unwrap();
    while let Some(r) = rows.next().unwrap() {
        let mut cells: Vec<String> = (1..8)
            .map(|i| format!("{:?}", r.get::<_, rusqlite::types::Value>(i).unwrap()))
            .collect();
        let report: Option<String> = r.get(8).unwrap();
        cells.push(match report {
            None => "NULL".into(),
            Some(t) => {
                let mut v: serde_json::Value = serde_json::from_str(&t).unwrap();
                v.as_object_mut().unwrap().remove("timings_ms");
                v.to_string()
            }
        });
        let path: String = r.get(0).unwrap();
        assert!(
            parts.insert(path.clone(), cells).is_none(),
            "{path} indexed twice"
        );
    }
    let mut features = BTreeMap::new();
    let mut stmt = conn
        .prepare(
            "SELECT p.path, f.feature, f.kind, f.through, f.dx, f.dy, f.dz, f.height, f.shape, f.area,
                    f.dimensions, f.confidence FROM features f JOIN parts p ON p.id = f.part_id",
        )
        .unwrap();
    let mut rows = stmt.query([]).unwrap();
    while let Some(r) = rows.next().unwrap() {
        let key = (r.get::<_, String>(0).unwrap(), r.get::<_, i64>(1).unwrap());
        let cells = (2..12)
            .map(|i| format!("{:?}", r.get::<_, rusqlite::types::Value>(i).unwrap()))
            .collect();
        assert!(
            features.insert(key.clone(), cells).is_none(),
            "{key:?} twice"
        );
    }
    (parts, features)
}

/// Every part holds all its features and nothing else: no half part.
fn assert_whole_parts(db: &Path) {
    let bad = count(
        db,
        "SELECT count(*) FROM parts p WHERE p.status = 'ok' AND p.features !=
           (SELECT count(*) FROM features f WHERE f.part_id = p.id)",
    );
    assert_eq!(bad, 0, "a part with some of its features only");
    let orphans = count(
        db,
        "SELECT count(*) FROM features f WHERE NOT EXISTS (SELECT 1 FROM parts p WHERE p.id = f.part_id AND p.status = 'ok')",
    );
    assert_eq!(orphans, 0);
}

#[test]
fn batch_indexes_the_fixtures_truth_failures_as_rows_and_a_rerun_skips() {
    let dir = scratch("truth");
    let folder = dir.join("parts");
    let linked = link_fixtures(&folder, &SHARP, &["raw", "uniform2"]);
    std::fs::create_dir_all(folder.join("bad")).unwrap();
    std::fs::write(
        folder.join("bad/garbage.stl"),
        b"solid x\nfacet normal oops\n",
    )
    .unwrap();
    std::fs::write(folder.join("bad/empty.obj"), b"").unwrap();
    std::fs::write(folder.join("bad/notes.txt"), b"not a mesh").unwrap();
    // The same bytes under another name: indexed once.
    // (`zz/` is listed after the families, so the original is the one indexed.)
    std::fs::create_dir_all(folder.join("zz")).unwrap();
    std::fs::copy(
        fixtures().join("combo/disk_mix.raw.ply"),
        folder.join("zz/copy.ply"),
    )
    .unwrap();
    let db = dir.join("index.sqlite");
    let out = run(&[
        "batch",
        p(&folder),
        "--db",
        p(&db),
        "--jobs",
        "2",
        "--skip-heat",
    ]);
    ok(out.clone());
    let n = linked.len() as i64;
    assert!(n >= 70, "{n} fixture meshes");
    assert_eq!(count(&db, "SELECT count(*) FROM parts"), n + 2);
    assert_eq!(
        count(&db, "SELECT count(*) FROM parts WHERE status = 'ok'"),
        n
    );
    // The failures: one line each naming the file, no report.
    let conn = open(&db);
    let mut stmt = conn
        .prepare(
            "SELECT path, error, report IS NULL FROM parts WHERE status = 'error' ORDER BY path",
        )
        .unwrap();
    let errors: Vec<(String, String, bool)> = stmt
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(errors.len(), 2);
    assert_eq!(errors[0].0, "bad/empty.obj");
    assert!(
        errors[0].1.contains("empty.obj") && errors[0].1.contains("empty file"),
        "{}",
        errors[0].1
    );
    assert_eq!(errors[1].0, "bad/garbage.stl");
    assert!(
        errors[1].1.contains("garbage.stl") && !errors[1].1.contains('\n'),
        "{}",
        errors[1].1
    );
    assert!(errors.iter().all(|e| e.2));
    assert_whole_parts(&db);

    // Every truth feature is in the index: same kind, through, profile shape, height within 1%.
    for rel in &linked {
        let truth = truth_of(rel);
        let want = truth["features"].as_array().unwrap();
        let mut stmt = conn
            .prepare(
                "SELECT f.kind, f.through, f.shape, f.height FROM features f JOIN parts p ON p.id = f.part_id
                 WHERE p.path = ?1",
            )
            .unwrap();
        let have: Vec<(String, bool, String, f64)> = stmt
            .query_map([rel], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))
            .unwrap()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(have.len(), want.len(), "{rel}: {have:?}");
        for t in want {
            let h = t["height"].as_f64().unwrap();
            let hit = have.iter().any(|(k, th, s, hh)| {
                k == t["kind"].as_str().unwrap()
                    && *th == t["through"].as_bool().unwrap()
                    && s == t["profile"]["shape"].as_str().unwrap()
                    && (hh - h).abs() <= 0.01 * h
            });
            assert!(hit, "{rel}: truth feature {t} not indexed; have {have:?}");
        }
    }

    // find answers the issue's question as the truth does.
    let answer = ok(run(&[
        "find",
        p(&db),
        "--kind",
        "pocket",
        "--through",
        "--shape",
        "circle",
        "--radius",
        "3.9..4.1",
        "--min-height",
        "19.5",
        "--parts",
        "--json",
    ]));
    let got: BTreeSet<String> = serde_json::from_str::<serde_json::Value>(&answer)
        .unwrap()
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["path"].as_str().unwrap().to_string())
        .collect();
    let expected: BTreeSet<String> = linked
        .iter()
        .filter(|rel| {
            truth_of(rel)["features"]
                .as_array()
                .unwrap()
                .iter()
                .any(|t| {
                    let r = t["profile"]["measures"]["radius"].as_f64().unwrap_or(0.0);
                    t["kind"] == "pocket"
                        && t["through"] == true
                        && t["profile"]["shape"] == "circle"
                        && (3.9..=4.1).contains(&r)
                        && t["height"].as_f64().unwrap() >= 19.5
                })
        })
        .cloned()
        .collect();
    assert!(!expected.is_empty());
    assert_eq!(got, expected);
    // Hexagonal bosses, as a table: one line per feature after the header.
    let table = ok(run(&[
        "find",
        p(&db),
        "--kind",
        "protrusion",
        "--shape",
        "hexagon",
    ]));
    let hexes = linked
        .iter()
        .map(|rel| {
            truth_of(rel)["features"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|t| t["kind"] == "protrusion" && t["profile"]["shape"] == "hexagon")
                .count()
        })
        .sum::<usize>();
    assert!(hexes > 0);
    assert_eq!(table.lines().count(), hexes + 1, "{table}");
    let errors = ok(run(&["find", p(&db), "--errors"]));
    assert!(errors.contains("bad/garbage.stl") && errors.contains("bad/empty.obj"));

    // A rerun recognizes nothing and changes nothing.
    let before = dump(&db);
    let out = run(&["batch", p(&folder), "--db", p(&db), "--skip-heat"]);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    ok(out);
    assert!(
        stderr.contains(&format!(
            "0 parts indexed, 0 failed, {} already indexed",
            n + 3
        )),
        "{stderr}"
    );
    assert_eq!(dump(&db), before);
    // --retry-errors tries the failures again (they fail again, same rows).
    ok(run(&[
        "batch",
        p(&folder),
        "--db",
        p(&db),
        "--skip-heat",
        "--retry-errors",
    ]));
    assert_eq!(dump(&db), before);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn kill_9_at_any_point_then_a_rerun_gives_the_uninterrupted_index() {
    let dir = scratch("kill");
    let folder = dir.join("parts");
    let linked = link_fixtures(&folder, &SHARP, &["raw", "uniform2", "noisy"]);
    std::fs::write(folder.join("broken.off"), b"OFF\n3 1 0\n0 0 0\n1 0 0\n").unwrap();
    let total = linked.len() as i64 + 1;
    let args = |db: &Path| {
        vec![
            "batch".to_string(),
            p(&folder).to_string(),
            "--db".into(),
            p(db).to_string(),
            "--jobs".into(),
            "2".into(),
            "--skip-heat".into(),
        ]
    };
    let reference = dir.join("reference.sqlite");
    ok(run(&args(&reference)
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()));
    assert_eq!(count(&reference, "SELECT count(*) FROM parts"), total);

    // Killed right away (while the schema is made, or before), then after some parts, then
    // after more; each time the database holds whole parts only.
    let killed = dir.join("killed.sqlite");
    let mut at_kill = Vec::new();
    for wait_for in [0, total / 5, total / 2] {
        let mut child = bin()
            .args(args(&killed))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        loop {
            let n = if killed.exists() && wait_for > 0 {
                Connection::open_with_flags(&killed, OpenFlags::SQLITE_OPEN_READ_ONLY)
                    .and_then(|c| c.query_row("SELECT count(*) FROM parts", [], |r| r.get(0)))
                    .unwrap_or(0i64)
            } else {
                0
            };
            if n >= wait_for || start.elapsed() > Duration::from_secs(120) {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        child.kill().unwrap(); // SIGKILL
        let status = child.wait().unwrap();
        assert!(!status.success(), "the run ended before it was killed");
        // Killed before the schema was made, the file may exist with no table yet: that
        // holds nothing, and the rerun makes the schema.
        let has_schema = killed.exists()
            && count(
                &killed,
                "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'parts'",
            ) == 1;
        if has_schema {
            let n = count(&killed, "SELECT count(*) FROM parts");
            assert!(n < total, "killed after the end ({n} of {total})");
            assert_whole_parts(&killed);
            at_kill.push(n);
        }
    }
    assert!(
        at_kill.last().is_some_and(|&n| n >= total / 2),
        "{at_kill:?}"
    );
    let out = run(&args(&killed).iter().map(String::as_str).collect::<Vec<_>>());
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    ok(out);
    let done_before = *at_kill.last().unwrap();
    assert!(
        stderr.contains(&format!("{done_before} already indexed")),
        "{stderr}"
    );
    assert_eq!(count(&killed, "SELECT count(*) FROM parts"), total);
    let (a, b) = (dump(&reference), dump(&killed));
    assert_eq!(a.0.len(), b.0.len());
    for (path, row) in &a.0 {
        assert_eq!(Some(row), b.0.get(path), "part {path}");
    }
    assert_eq!(a.1, b.1, "feature rows");
    eprintln!("killed at {at_kill:?} of {total} parts; rerun equal to the uninterrupted index");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `rotated/rot_x.raw.ply` -> `x`; `combo/x.uniform2.ply` -> `x`.
fn part_name(path: &str) -> String {
    let file = path.rsplit('/').next().unwrap();
    let base = file.split('.').next().unwrap();
    base.strip_prefix("rot_").unwrap_or(base).to_string()
}

#[test]
fn similar_ranks_a_part_s_rotated_and_remeshed_copies_first() {
    let dir = scratch("similar");
    let db = dir.join("index.sqlite");
    // Every fixture but the scans (glob patterns, as a user quoting them would give).
    let root = fixtures();
    let patterns: Vec<String> = [
        "uniform2.ply",
        "raw.ply",
        "noisy.ply",
        "scad.stl",
        "uniform1.ply",
    ]
    .iter()
    .map(|v| format!("{}/*/*.{v}", root.display()))
    .collect();
    let mut args = vec!["batch".to_string()];
    args.extend(patterns);
    args.extend(["--db".into(), p(&db).into(), "--skip-heat".into()]);
    ok(run(&args.iter().map(String::as_str).collect::<Vec<_>>()));
    let paths: Vec<String> = {
        let conn = open(&db);
        let mut stmt = conn.prepare("SELECT path FROM parts").unwrap();
        stmt.query_map([], |r| r.get(0))
            .unwrap()
            .collect::<Result<_, _>>()
            .unwrap()
    };
    assert!(paths.len() > 190, "{}", paths.len());
    let rotated: BTreeSet<String> = paths
        .iter()
        .filter(|p| p.rsplit('/').next().unwrap().starts_with("rot_"))
        .map(|p| part_name(p))
        .collect();
    assert_eq!(rotated.len(), 7, "{rotated:?}");
    // A copy whose recognized features are not its truth's (kind, through, profile shape) is
    // not the same part to the index: those are listed, not ranked.
    let conn = open(&db);
    let recognized_as_truth = |path: &str| {
        let mut stmt = conn
            .prepare(
                "SELECT f.kind, f.through, f.shape FROM features f JOIN parts p ON p.id = f.part_id
                 WHERE p.path = ?1",
            )
            .unwrap();
        let mut have: Vec<(String, bool, String)> = stmt
            .query_map([path], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))
            .unwrap()
            .collect::<Result<_, _>>()
            .unwrap();
        let rel = path.strip_prefix(&format!("{}/", root.display())).unwrap();
        let mut want: Vec<(String, bool, String)> = truth_of(rel)["features"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| {
                (
                    t["kind"].as_str().unwrap().to_string(),
                    t["through"].as_bool().unwrap(),
                    t["profile"]["shape"].as_str().unwrap().to_string(),
                )
            })
            .collect();
        have.sort();
        want.sort();
        have == want
    };
    let misread: Vec<&String> = paths
        .iter()
        .filter(|p| rotated.contains(&part_name(p)) && !recognized_as_truth(p))
        .collect();
    eprintln!("copies recognized unlike their truth (not ranked): {misread:?}");
    // The recognizer's own misses on noisy meshes (README: profile accuracy 0.952 there).
    assert!(misread.len() <= 3, "{misread:?}");
    let mut checked = 0;
    for query in &paths {
        let name = part_name(query);
        if !rotated.contains(&name) || misread.contains(&query) {
            continue;
        }
        let copies: BTreeSet<&String> = paths
            .iter()
            .filter(|p| *p != query && part_name(p) == name && !misread.contains(p))
            .collect();
        assert!(copies.len() >= 3, "{name}: {copies:?}");
        let out = ok(run(&[
            "similar",
            p(&db),
            query,
            "--top",
            &(copies.len() + misread.len()).to_string(),
            "--json",
        ]));
        let ranked: Vec<serde_json::Value> = serde_json::from_str(&out).unwrap();
        let top: BTreeSet<String> = ranked
            .iter()
            .map(|r| r["path"].as_str().unwrap().to_string())
            .filter(|p| !misread.contains(&p))
            .take(copies.len())
            .collect();
        let want: BTreeSet<String> = copies.iter().map(|s| s.to_string()).collect();
        assert_eq!(top, want, "{query}: {out}");
        checked += 1;
    }
    assert!(checked >= 40, "{checked} queries");
    // A mesh file that is not indexed (a rotated part written again as OBJ: other bytes) is
    // recognized and compared.
    let mesh = shape_terra::read_mesh(&root.join("rotated/rot_pocket_slot.raw.ply")).unwrap();
    let obj = dir.join("again.obj");
    crate::support::write_obj(&mesh, &obj);
    let out = ok(run(&[
        "similar",
        p(&db),
        p(&obj),
        "--top",
        "4",
        "--skip-heat",
    ]));
    for line in out.lines().skip(1) {
        assert!(line.contains("pocket_slot."), "{out}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The C ABI's pieces of a batch (`st_inputs_list`, `st_part_recognize`, `st_part_json`,
/// `st_index_insert_part`), as the Python package's Dask batch calls them, write the index that
/// `shape-terra batch` writes: every part row and feature row equal, failures included.
#[test]
fn the_c_abi_batch_writes_the_index_of_shape_terra_batch() {
    use shape_terra::ffi::*;
    use std::ffi::{CStr, CString};
    use std::ptr;
    let last_error = || {
        unsafe { CStr::from_ptr(st_last_error()) }
            .to_string_lossy()
            .into_owned()
    };
    let dir = scratch("abi");
    let folder = dir.join("parts");
    let linked = link_fixtures(&folder, &["combo", "through", "nested"], &["raw"]);
    std::fs::create_dir_all(folder.join("bad")).unwrap();
    std::fs::write(
        folder.join("bad/garbage.stl"),
        b"solid x\nfacet normal oops\n",
    )
    .unwrap();
    std::fs::copy(
        fixtures().join("combo/disk_mix.raw.ply"),
        folder.join("zz_copy.ply"),
    )
    .unwrap();
    let cli_db = dir.join("cli.sqlite");
    let out = run(&[
        "batch",
        p(&folder),
        "--db",
        p(&cli_db),
        "--jobs",
        "2",
        "--threads",
        "1",
        "--skip-heat",
    ]);
    ok(out);

    // The inputs, as the batch selects them.
    let arg = CString::new(p(&folder)).unwrap();
    let args = [arg.as_ptr()];
    let mut inputs = ptr::null_mut();
    assert_eq!(
        unsafe { st_inputs_list(args.as_ptr(), 1, &mut inputs) },
        st_status::ST_OK,
        "{}",
        last_error()
    );
    let n = unsafe { st_inputs_count(inputs) };
    let text =
        |s: *const std::ffi::c_char| unsafe { CStr::from_ptr(s) }.to_str().unwrap().to_string();
    let listed: Vec<(String, String)> = (0..n)
        .map(|k| unsafe {
            (
                text(st_inputs_file(inputs, k)),
                text(st_inputs_path(inputs, k)),
            )
        })
        .collect();
    let mut expected: Vec<String> = linked.clone();
    expected.push("bad/garbage.stl".into());
    expected.push("zz_copy.ply".into());
    expected.sort();
    let shown: Vec<String> = listed.iter().map(|(_, s)| s.clone()).collect();
    assert_eq!(shown, expected);
    assert!(unsafe { st_inputs_file(inputs, n) }.is_null());
    unsafe { st_inputs_free(inputs) };

    // Each part recognized into a row, its JSON written by the index's writer.
    let params = st_params_default();
    let settings = CString::new(r#"{"skip_heat": true, "threads": 1}"#).unwrap();
    assert_eq!(
        unsafe { st_params_set_json(params, settings.as_ptr()) },
        st_status::ST_OK
    );
    let abi_db = CString::new(p(&dir.join("abi.sqlite"))).unwrap();
    let mut index = ptr::null_mut();
    assert_eq!(
        unsafe { st_index_open(abi_db.as_ptr(), &mut index) },
        st_status::ST_OK
    );
    let mut rows = Vec::new();
    for (file, shown) in &listed {
        let (file, shown) = (
            CString::new(file.as_str()).unwrap(),
            CString::new(shown.as_str()).unwrap(),
        );
        let mut part = ptr::null_mut();
        let status = unsafe {
            st_part_recognize(
                file.as_ptr(),
                shown.as_ptr(),
                ptr::null(),
                params,
                &mut part,
            )
        };
        assert_eq!(status, st_status::ST_OK, "{}", last_error());
        let json = unsafe { CStr::from_ptr(st_part_json(part)) }.to_owned();
        unsafe { st_part_free(part) };
        let mut inserted = false;
        let status = unsafe { st_index_insert_part(index, json.as_ptr(), &mut inserted) };
        assert_eq!(status, st_status::ST_OK, "{}", last_error());
        // The copy's bytes are the original's: indexed once, under the first name.
        assert_eq!(
            inserted,
            !shown.to_str().unwrap().starts_with("zz_"),
            "{shown:?}"
        );
        rows.push(json);
    }
    // A row written again is skipped, and the index knows its bytes.
    let mut inserted = true;
    assert_eq!(
        unsafe { st_index_insert_part(index, rows[0].as_ptr(), &mut inserted) },
        st_status::ST_OK
    );
    assert!(!inserted);
    let row0: serde_json::Value = serde_json::from_str(rows[0].to_str().unwrap()).unwrap();
    let sha = CString::new(row0["sha256"].as_str().unwrap()).unwrap();
    let mut found = false;
    assert_eq!(
        unsafe { st_index_contains(index, sha.as_ptr(), &mut found) },
        st_status::ST_OK
    );
    assert!(found);
    // Text that is not a part row is refused with a message, and nothing is written.
    for bad in [
        r#"{"path": "x"}"#,
        r#"{"path": "x", "sha256": "00", "seconds": 0, "status": "error", "error": "e", "report": null}"#,
        r#"{"path": "x", "sha256": "0000000000000000000000000000000000000000000000000000000000000000", "seconds": 0, "status": "ok", "error": "e", "report": null}"#,
    ] {
        let bad = CString::new(bad).unwrap();
        let status = unsafe { st_index_insert_part(index, bad.as_ptr(), ptr::null_mut()) };
        assert_eq!(status, st_status::ST_ERR_INVALID_ARGUMENT);
        assert!(last_error().contains("not a part row"), "{}", last_error());
    }
    unsafe { st_index_free(index) };
    unsafe { st_params_free(params) };
    assert_eq!(dump(&cli_db), dump(&dir.join("abi.sqlite")));
    let errors = count(&cli_db, "SELECT count(*) FROM parts WHERE status = 'error'");
    assert_eq!(errors, 1);

    // A missing input is refused naming it; a file that cannot be hashed too.
    let missing = CString::new(p(&dir.join("missing"))).unwrap();
    let mut inputs = ptr::null_mut();
    let status = unsafe { st_inputs_list([missing.as_ptr()].as_ptr(), 1, &mut inputs) };
    assert_eq!(status, st_status::ST_ERR_IO);
    assert!(inputs.is_null());
    assert!(
        last_error().contains("no such file or folder"),
        "{}",
        last_error()
    );
    let mut part = ptr::null_mut();
    let status = unsafe {
        st_part_recognize(
            missing.as_ptr(),
            missing.as_ptr(),
            ptr::null(),
            ptr::null(),
            &mut part,
        )
    };
    assert_eq!(status, st_status::ST_ERR_IO);
    assert!(part.is_null());
    assert!(last_error().contains("cannot read"), "{}", last_error());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The batch's C ABI refuses NULL and malformed arguments with a status and a message, frees
/// NULL as a no-op, and refuses a database that is not an index.
#[test]
fn the_batch_abi_refuses_bad_arguments_with_a_message() {
    use shape_terra::ffi::*;
    use std::ffi::{CStr, CString};
    use std::ptr;
    let last_error = || {
        unsafe { CStr::from_ptr(st_last_error()) }
            .to_string_lossy()
            .into_owned()
    };
    let invalid = st_status::ST_ERR_INVALID_ARGUMENT;
    let mut inputs = ptr::null_mut();
    assert_eq!(
        unsafe { st_inputs_list(ptr::null(), 1, &mut inputs) },
        invalid
    );
    let nulls = [ptr::null()];
    assert_eq!(
        unsafe { st_inputs_list(nulls.as_ptr(), 1, &mut inputs) },
        invalid
    );
    assert!(
        last_error().contains("paths[0] is NULL"),
        "{}",
        last_error()
    );
    // No paths: an empty list.
    assert_eq!(
        unsafe { st_inputs_list(ptr::null(), 0, &mut inputs) },
        st_status::ST_OK
    );
    assert_eq!(unsafe { st_inputs_count(inputs) }, 0);
    assert!(unsafe { st_inputs_path(inputs, 0) }.is_null());
    unsafe { st_inputs_free(inputs) };
    assert_eq!(unsafe { st_inputs_count(ptr::null()) }, 0);

    let file = CString::new(p(&fixtures().join("combo/disk_mix.raw.ply"))).unwrap();
    let mut part = ptr::null_mut();
    let status = unsafe {
        st_part_recognize(
            file.as_ptr(),
            ptr::null(),
            ptr::null(),
            ptr::null(),
            &mut part,
        )
    };
    assert_eq!(status, invalid);
    assert!(last_error().contains("`path` is NULL"), "{}", last_error());
    let short = CString::new("abc").unwrap();
    let status = unsafe {
        st_part_recognize(
            file.as_ptr(),
            file.as_ptr(),
            short.as_ptr(),
            ptr::null(),
            &mut part,
        )
    };
    assert_eq!(status, invalid);
    assert!(last_error().contains("64 hex digits"), "{}", last_error());
    assert!(part.is_null());
    assert!(unsafe { st_part_json(ptr::null()) }.is_null());

    let dir = scratch("abi-bad");
    let not_index = dir.join("other.sqlite");
    Connection::open(&not_index)
        .unwrap()
        .execute_batch("CREATE TABLE parts (id INTEGER PRIMARY KEY);")
        .unwrap();
    let db = CString::new(p(&not_index)).unwrap();
    let mut index = ptr::null_mut();
    assert_eq!(
        unsafe { st_index_open(db.as_ptr(), &mut index) },
        st_status::ST_ERR_IO
    );
    assert!(index.is_null());
    assert!(
        last_error().contains("not a feature index"),
        "{}",
        last_error()
    );
    let mut found = false;
    let sha = CString::new("00").unwrap();
    assert_eq!(
        unsafe { st_index_contains(ptr::null(), sha.as_ptr(), &mut found) },
        invalid
    );
    assert_eq!(
        unsafe { st_index_insert_part(ptr::null(), sha.as_ptr(), ptr::null_mut()) },
        invalid
    );
    unsafe {
        st_inputs_free(ptr::null_mut());
        st_part_free(ptr::null_mut());
        st_index_free(ptr::null_mut());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A report of `features` (JSON objects holding at least what varies: kind, class, open
/// ends, hole), each with the same made-up measures.
fn hand_made_report(features: &[serde_json::Value]) -> shape_terra::Report {
    let features: Vec<serde_json::Value> = features
        .iter()
        .enumerate()
        .map(|(i, extra)| {
            let mut f = serde_json::json!({
                "id": i, "kind": "pocket", "through": false, "direction": [0, 0, 1],
                "height": 5.0, "centroid": [0, 0, 0], "base_point": [0, 0, 0],
                "cross_section": {"shape": "rectangle", "area": 40.0,
                                  "dimensions": {"width": 4.0, "length": 10.0}, "outline": []},
                "vertices": [0, 1, 2], "confidence": 0.9
            });
            for (k, v) in extra.as_object().unwrap() {
                f[k] = v.clone();
            }
            f
        })
        .collect();
    serde_json::from_value(serde_json::json!({
        "schema": "shape-terra/report/v1",
        "input": {"path": "", "vertices": 3, "faces": 1, "units": "mm"},
        "params": {}, "leftover": [], "timings_ms": {}, "features": features
    }))
    .unwrap()
}

/// `find --class` and `--open-ends` on an index holding reports with classes (written through
/// the library's index API: the recognizer does not set classes on the fixtures yet).
#[test]
fn find_selects_by_class_and_open_ends() {
    use shape_terra::index::{Outcome, PartRow, insert_part, open_write};
    let dir = scratch("find_class");
    let db = dir.join("index.db");
    let mut conn = open_write(&db).unwrap();
    let parts = [
        (
            "a.stl",
            vec![
                serde_json::json!({"class": "slot", "open_ends": 2}),
                serde_json::json!({"class": "hole", "through": true,
                    "hole": {"type": "counterbore", "diameter": 6.0, "depth": 5.0,
                             "bottom": "through"}}),
            ],
        ),
        (
            "b.stl",
            vec![
                serde_json::json!({"class": "slot", "open_ends": 1}),
                serde_json::json!({"kind": "protrusion"}),
            ],
        ),
    ];
    for (k, (path, features)) in parts.iter().enumerate() {
        let row = PartRow {
            path: path.to_string(),
            sha256: format!("{k}").repeat(64),
            seconds: 0.0,
            outcome: Outcome::Ok(Box::new(hand_made_report(features))),
        };
        assert!(insert_part(&mut conn, &row).unwrap());
    }
    drop(conn);
    let found = |args: &[&str]| -> Vec<(String, i64)> {
        let mut all = vec!["find", p(&db), "--json"];
        all.extend(args);
        let v: serde_json::Value = serde_json::from_str(&ok(run(&all))).unwrap();
        v.as_array()
            .unwrap()
            .iter()
            .map(|f| {
                (
                    f["path"].as_str().unwrap().to_string(),
                    f["feature"].as_i64().unwrap(),
                )
            })
            .collect()
    };
    let slots = found(&["--class", "slot"]);
    assert_eq!(slots, [("a.stl".into(), 0), ("b.stl".into(), 0)]);
    assert_eq!(
        found(&["--class", "slot", "--open-ends", "2"]),
        [("a.stl".into(), 0)]
    );
    assert_eq!(found(&["--open-ends", "1"]), [("b.stl".into(), 0)]);
    assert_eq!(found(&["--class", "hole"]), [("a.stl".into(), 1)]);
    assert!(found(&["--class", "boss"]).is_empty());
    // The JSON carries the new columns, NULL where the report had none.
    let all: serde_json::Value =
        serde_json::from_str(&ok(run(&["find", p(&db), "--json"]))).unwrap();
    let hole = &all[1];
    assert_eq!(
        (&hole["class"], &hole["hole_type"], &hole["open_ends"]),
        (
            &serde_json::json!("hole"),
            &serde_json::json!("counterbore"),
            &serde_json::Value::Null
        )
    );
    assert_eq!(all[3]["class"], serde_json::Value::Null);
    // The table shows the hole's type next to its class.
    let table = ok(run(&["find", p(&db), "--class", "hole"]));
    assert!(table.lines().next().unwrap().contains("class"), "{table}");
    assert!(table.contains("hole (counterbore)"), "{table}");
    // A name that is no class is refused with the list of classes.
    let o = run(&["find", p(&db), "--class", "holes"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("\"holes\" is not a class")
            && err.contains("passage")
            && err.contains("fillet"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An index written before the machining columns, never reopened for writing, is still
/// queried: its features have no class.
#[test]
fn find_reads_an_index_from_before_the_class_columns() {
    let dir = scratch("find_old");
    let db = dir.join("old.db");
    Connection::open(&db)
        .unwrap()
        .execute_batch(
            "CREATE TABLE parts (id INTEGER PRIMARY KEY, path TEXT NOT NULL,
               sha256 TEXT NOT NULL UNIQUE, status TEXT NOT NULL, error TEXT, vertices INTEGER,
               faces INTEGER, units TEXT, features INTEGER, seconds REAL, report TEXT);
             CREATE TABLE features (part_id INTEGER NOT NULL REFERENCES parts(id),
               feature INTEGER NOT NULL, kind TEXT NOT NULL, through INTEGER NOT NULL,
               dx REAL, dy REAL, dz REAL, height REAL, shape TEXT, area REAL, dimensions TEXT,
               confidence REAL, PRIMARY KEY (part_id, feature));
             INSERT INTO parts (path, sha256, status, features) VALUES ('old.stl', 'aa', 'ok', 1);
             INSERT INTO features (part_id, feature, kind, through, dx, dy, dz, height, shape,
               area, dimensions, confidence)
               VALUES (1, 0, 'pocket', 1, 0, 0, 1, 8, 'circle', 28.3, '{\"radius\": 3}', 0.9);",
        )
        .unwrap();
    let all: serde_json::Value =
        serde_json::from_str(&ok(run(&["find", p(&db), "--json"]))).unwrap();
    assert_eq!(all.as_array().unwrap().len(), 1);
    assert_eq!(all[0]["class"], serde_json::Value::Null);
    let holes: serde_json::Value =
        serde_json::from_str(&ok(run(&["find", p(&db), "--class", "hole", "--json"]))).unwrap();
    assert_eq!(holes, serde_json::json!([]));
    // find opened it read-only: the columns were not added.
    let cols = count(
        &db,
        "SELECT count(*) FROM pragma_table_info('features') WHERE name = 'class'",
    );
    assert_eq!(cols, 0);
    std::fs::remove_dir_all(&dir).unwrap();
}
