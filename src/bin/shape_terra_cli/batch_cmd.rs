//! `shape-terra batch`: every mesh file under the given folders, files or glob patterns,
//! recognized on `--jobs` threads and written to the feature index (index-v1).
//!
//! The file list is streamed: a walker thread lists the inputs into a bounded queue, each job
//! hashes a file, skips it when its SHA-256 is indexed already, recognizes it and hands the
//! report to the writer (this thread) through a queue as short as the number of jobs, which
//! commits each part with its features in one transaction and forgets it. At most `2 jobs`
//! parts are held at once, whatever the folder's size. A file that cannot be read or analysed
//! becomes a row with its error; an internal error on one part (a panic) too.

use crate::common::CliError;
use crate::index_db::{self, Outcome, PartRow, db_error};
use crate::params_args::ParamArgs;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sha2::{Digest, Sha256};
use shape_terra::Params;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The extensions a folder or pattern is searched for (files named on the command line are
/// taken whatever their name; the reader goes by content).
pub const MESH_EXTENSIONS: [&str; 7] = ["stl", "ply", "obj", "off", "bdf", "nas", "dat"];

/// Arguments of `batch`.
#[derive(Debug, clap::Args)]
pub struct BatchArgs {
    /// Folders (searched recursively for .stl, .ply, .obj, .off, .bdf, .nas and .dat files),
    /// mesh files, or glob patterns (`'parts/**/*.stl'`, quoted so that the shell leaves them).
    #[arg(required = true, value_name = "PATH")]
    pub paths: Vec<String>,
    /// The index to write (SQLite, index-v1); created if missing, added to if not.
    #[arg(long, value_name = "OUT.sqlite")]
    pub db: PathBuf,
    /// Parts recognized at once [default: the number of cores].
    #[arg(long, short, value_name = "N")]
    pub jobs: Option<usize>,
    /// Recognize again the parts recorded as failed (they are skipped otherwise, as every
    /// indexed part is).
    #[arg(long)]
    pub retry_errors: bool,
    #[command(flatten)]
    pub params: ParamArgs,
    /// How stage 5 forms features: `rims` or `paper` [default: rims].
    #[arg(long, value_name = "METHOD")]
    pub method: Option<String>,
    /// Skip the heat stages 1 to 4 (features from the part's faces alone; `rims` only).
    #[arg(long)]
    pub skip_heat: bool,
}

/// One input file: where to read it, and the path the index records.
#[derive(Debug, Clone)]
pub struct Input {
    /// The file to open.
    pub file: PathBuf,
    /// As given on the command line, or relative to the folder given.
    pub shown: String,
}

fn has_mesh_extension(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MESH_EXTENSIONS.iter().any(|m| e.eq_ignore_ascii_case(m)))
}

fn is_pattern(s: &str) -> bool {
    s.contains(['*', '?', '['])
}

/// Calls `each` on every mesh file of `dir`, recursively, in name order; relative paths are
/// taken from `root`. Symbolic links to files are followed, links to folders are not (no
/// cycles). Stops and returns false as soon as `each` does.
fn walk(root: &Path, dir: &Path, each: &mut dyn FnMut(Input) -> bool) -> Result<bool, CliError> {
    let read = std::fs::read_dir(dir).map_err(|e| CliError::Input {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut entries: Vec<_> = read.filter_map(|e| e.ok()).collect();
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let path = e.path();
        let Ok(kind) = e.file_type() else { continue };
        if kind.is_dir() {
            if !walk(root, &path, each)? {
                return Ok(false);
            }
        } else if (kind.is_file() || (kind.is_symlink() && path.is_file()))
            && has_mesh_extension(&path)
        {
            let rel = path.strip_prefix(root).unwrap_or(&path);
            let input = Input {
                shown: rel.to_string_lossy().into_owned(),
                file: path.clone(),
            };
            if !each(input) {
                return Ok(false);
            }
        }
    }
    Ok(true)
}

/// Calls `each` on every input the command line names, in order (module docs); stops when
/// `each` returns false. A path that is neither a file, a folder nor a pattern is an error; a
/// pattern that matches nothing is a warning (printed when `warn`).
pub fn for_each_input(
    paths: &[String],
    warn: bool,
    each: &mut dyn FnMut(Input) -> bool,
) -> Result<(), CliError> {
    for arg in paths {
        let p = Path::new(arg);
        if p.is_dir() {
            if !walk(p, p, each)? {
                return Ok(());
            }
        } else if p.is_file() {
            if !each(Input {
                file: p.to_path_buf(),
                shown: arg.clone(),
            }) {
                return Ok(());
            }
        } else if is_pattern(arg) {
            let matches = glob::glob(arg).map_err(|e| CliError::Input {
                path: p.to_path_buf(),
                message: format!("bad pattern: {e}"),
            })?;
            let mut any = false;
            for m in matches.filter_map(|m| m.ok()) {
                any = true;
                if m.is_dir() {
                    if !walk(&m, &m, each)? {
                        return Ok(());
                    }
                } else if m.is_file()
                    && has_mesh_extension(&m)
                    && !each(Input {
                        shown: m.to_string_lossy().into_owned(),
                        file: m,
                    })
                {
                    return Ok(());
                }
            }
            if !any && warn {
                eprintln!("shape-terra: warning: {arg}: the pattern matches no file");
            }
        } else {
            return Err(CliError::Input {
                path: p.to_path_buf(),
                message: "no such file or folder".into(),
            });
        }
    }
    Ok(())
}

/// Hex SHA-256 of a file's bytes.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

impl BatchArgs {
    /// The pipeline's parameters: the flags, and when `--threads` is not given, the cores
    /// shared among the jobs.
    pub fn params(&self, jobs: usize, cores: usize) -> Result<Params, CliError> {
        let mut p = Params::default();
        if self.params.threads.is_none() {
            p.spectrum.threads = (cores / jobs).max(1);
        }
        self.params.apply(&mut p)?;
        if let Some(m) = &self.method {
            p.set_text("method", m).map_err(|e| CliError::Params(e.0))?;
        }
        if self.skip_heat {
            p.skip_heat = true;
        }
        Ok(p)
    }
}

/// What a job hands to the writer.
enum Message {
    /// Indexed before (by its bytes).
    Skipped,
    /// Could not even be hashed: not indexed, reported.
    Unreadable(String),
    /// Recognized or failed: a row to write.
    Row(PartRow),
}

/// Recognizes one input (never panics: an internal error becomes the part's error).
fn recognize_one(input: &Input, params: &Params, sha256: String) -> PartRow {
    let t = Instant::now();
    let options = crate::common::read_options();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        shape_terra::pipeline::read_and_recognize(
            &input.file,
            &options,
            params,
            &mut shape_terra::pipeline::Silent,
        )
    }));
    let seconds = t.elapsed().as_secs_f64();
    let outcome = match result {
        Ok(Ok((_, recognized))) => {
            let mut report = recognized.report;
            report.input.path = input.shown.clone();
            Outcome::Ok(Box::new(report))
        }
        Ok(Err(e)) => Outcome::Error(
            CliError::from_pipeline(&input.file, e)
                .to_string()
                .replace(['\n', '\r'], " "),
        ),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Outcome::Error(format!(
                "{}: internal error: {}",
                input.file.display(),
                msg.replace(['\n', '\r'], " ")
            ))
        }
    };
    PartRow {
        path: input.shown.clone(),
        sha256,
        seconds,
        outcome,
    }
}

fn job(
    inputs: &Mutex<Receiver<Input>>,
    out: &SyncSender<Message>,
    db: &Path,
    params: &Params,
) -> Result<(), CliError> {
    let conn = index_db::open_read(db)?;
    loop {
        let next = inputs.lock().unwrap_or_else(|e| e.into_inner()).recv();
        let Ok(input) = next else { return Ok(()) };
        let message = match sha256_file(&input.file) {
            Err(e) => Message::Unreadable(format!("{}: cannot read: {e}", input.file.display())),
            Ok(sha) => match index_db::is_indexed(&conn, &sha) {
                Ok(true) => Message::Skipped,
                Ok(false) => Message::Row(recognize_one(&input, params, sha)),
                Err(e) => return Err(db_error(db, e)),
            },
        };
        if out.send(message).is_err() {
            return Ok(()); // the writer stopped
        }
    }
}

fn progress_bar(quiet: bool, total: u64) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "[{bar:30}] {pos}/{len} parts, {msg}, {elapsed} elapsed, {eta} left",
    )
    .map(|s| s.progress_chars("=> "))
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_message("0 failed");
    bar.enable_steady_tick(Duration::from_millis(500));
    bar
}

/// Runs `batch`.
pub fn run(args: &BatchArgs, quiet: bool) -> Result<(), CliError> {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let jobs = args.jobs.unwrap_or(cores).max(1);
    let params = Arc::new(args.params(jobs, cores)?);
    params.check().map_err(|e| CliError::Params(e.0))?;

    // Count first (a listing only: nothing is held), so that the bar can tell the time left.
    let mut total = 0u64;
    for_each_input(&args.paths, true, &mut |_| {
        total += 1;
        true
    })?;

    let mut conn = index_db::open_write(&args.db)?;
    if args.retry_errors {
        index_db::delete_errors(&conn).map_err(|e| db_error(&args.db, e))?;
    }
    if let Some(indexed) = index_db::indexed_params(&conn).map_err(|e| db_error(&args.db, e))? {
        let mut now = params.to_json();
        let mut before = indexed;
        for m in [&mut now, &mut before] {
            m.remove("threads");
            m.remove("region_vertices");
        }
        if now != before {
            eprintln!(
                "shape-terra: warning: {}: parts indexed before used other parameters; those are skipped, not recognized again",
                args.db.display()
            );
        }
    }

    let (input_tx, input_rx) = sync_channel::<Input>(2 * jobs);
    let (out_tx, out_rx) = sync_channel::<Message>(jobs);
    let paths = args.paths.clone();
    let walker = std::thread::Builder::new()
        .name("walk".into())
        .spawn(move || for_each_input(&paths, false, &mut |input| input_tx.send(input).is_ok()))
        .map_err(|e| CliError::Params(format!("cannot start a thread: {e}")))?;
    let input_rx = Arc::new(Mutex::new(input_rx));
    let mut workers = Vec::new();
    for i in 0..jobs {
        let (inputs, out, params, db) = (
            Arc::clone(&input_rx),
            out_tx.clone(),
            Arc::clone(&params),
            args.db.clone(),
        );
        let w = std::thread::Builder::new()
            .name(format!("job-{i}"))
            .spawn(move || job(&inputs, &out, &db, &params))
            .map_err(|e| CliError::Params(format!("cannot start a thread: {e}")))?;
        workers.push(w);
    }
    drop(out_tx);

    let bar = progress_bar(quiet, total);
    let started = Instant::now();
    let (mut ok, mut failed, mut skipped, mut unreadable) = (0u64, 0u64, 0u64, 0u64);
    let mut write_error = None;
    for message in out_rx.iter() {
        match message {
            Message::Skipped => {
                skipped += 1;
                bar.set_length(bar.length().unwrap_or(1).saturating_sub(1));
            }
            Message::Unreadable(m) => {
                unreadable += 1;
                bar.suspend(|| eprintln!("shape-terra: warning: {m} (not indexed)"));
                bar.inc(1);
            }
            Message::Row(row) => {
                match index_db::insert_part(&mut conn, &row) {
                    Ok(true) => match row.outcome {
                        Outcome::Ok(_) => ok += 1,
                        Outcome::Error(_) => failed += 1,
                    },
                    Ok(false) => skipped += 1, // the same bytes twice in this run
                    Err(e) => {
                        write_error = Some(db_error(&args.db, e));
                        break;
                    }
                }
                bar.inc(1);
            }
        }
        bar.set_message(format!("{failed} failed, {skipped} skipped"));
    }
    drop(out_rx);
    bar.finish_and_clear();
    let _ = walker.join();
    let mut job_error = None;
    for w in workers {
        if let Ok(Err(e)) = w.join() {
            job_error.get_or_insert(e);
        }
    }
    if let Some(e) = write_error.or(job_error) {
        return Err(e);
    }
    if !quiet {
        eprintln!(
            "shape-terra: {}: {ok} parts indexed, {failed} failed, {skipped} already indexed{} in {:.1} s ({jobs} jobs)",
            args.db.display(),
            if unreadable > 0 {
                format!(", {unreadable} unreadable")
            } else {
                String::new()
            },
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
