//! `shape-terra batch`: every mesh file under the given folders, files or glob patterns,
//! recognized on `--jobs` threads and written to the feature index (index-v1).
//!
//! The file list is streamed: a walker thread lists the inputs into a bounded queue, each job
//! hashes a file, skips it when its SHA-256 is indexed already, recognizes it and hands the
//! report to the writer (this thread) through a queue as short as the number of jobs, which
//! commits each part with its features in one transaction and forgets it. At most `2 jobs`
//! parts are held at once, whatever the folder's size. A file that cannot be read or analysed
//! becomes a row with its error; an internal error on one part (a panic) too.

use crate::common::{CliError, db_error};
use crate::params_args::ParamArgs;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use shape_terra::Params;
use shape_terra::index::db::{self as index_db, Outcome, PartRow};
use shape_terra::index::{Input, for_each_input, recognize_part, sha256_file};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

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
                Ok(false) => Message::Row(recognize_part(
                    &input,
                    sha,
                    params,
                    &crate::common::read_options(),
                )),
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
    let mut warn =
        |arg: &str| eprintln!("shape-terra: warning: {arg}: the pattern matches no file");
    for_each_input(&args.paths, &mut warn, &mut |_| {
        total += 1;
        true
    })?;

    let mut conn = index_db::open_write(&args.db)?;
    if args.retry_errors {
        index_db::delete_errors(&conn).map_err(|e| db_error(&args.db, e))?;
    }
    if index_db::params_differ(&conn, &params).map_err(|e| db_error(&args.db, e))? {
        eprintln!(
            "shape-terra: warning: {}: {}",
            args.db.display(),
            index_db::PARAMS_DIFFER
        );
    }

    let (input_tx, input_rx) = sync_channel::<Input>(2 * jobs);
    let (out_tx, out_rx) = sync_channel::<Message>(jobs);
    let paths = args.paths.clone();
    let walker = std::thread::Builder::new()
        .name("walk".into())
        .spawn(move || {
            for_each_input(&paths, &mut |_| {}, &mut |input| {
                input_tx.send(input).is_ok()
            })
        })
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
