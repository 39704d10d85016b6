//! The `shape-terra` command-line tool: inspect a mesh (`info`), its spectrum (`spectrum`), its
//! heat retention (`heat`), and recognize its features (`recognize`, writing report-v1); over
//! many parts, `batch` writes a feature index (index-v1) that `find` and `similar` query.
//!
//! Exit codes: 0 when the command did its work (a report with no feature included), 1 when the
//! input cannot be read or analysed or an output cannot be written (one line on standard error
//! names the file and, where it applies, the line or byte), 2 for a command-line misuse
//! (clap's message), 101 for an internal error (a bug: a one-line message, never a backtrace).

#[path = "shape_terra_cli/batch_cmd.rs"]
mod batch_cmd;
#[path = "shape_terra_cli/common.rs"]
mod common;
#[path = "shape_terra_cli/find_cmd.rs"]
mod find_cmd;
#[path = "shape_terra_cli/heat_cmd.rs"]
mod heat_cmd;
#[path = "shape_terra_cli/info.rs"]
mod info;
#[path = "shape_terra_cli/params_args.rs"]
mod params_args;
#[path = "shape_terra_cli/progress_bars.rs"]
mod progress_bars;
#[path = "shape_terra_cli/recognize_cmd.rs"]
mod recognize_cmd;
#[path = "shape_terra_cli/similar_cmd.rs"]
mod similar_cmd;
#[path = "shape_terra_cli/spectrum_cmd.rs"]
mod spectrum_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Mechanical feature recognition (protrusions, pockets) on triangle meshes from a persistent
/// heat signature.
#[derive(Debug, Parser)]
#[command(name = "shape-terra", version, about)]
struct Cli {
    /// No progress bars (they are also off when standard error is not a terminal).
    #[arg(long, short, global = true)]
    quiet: bool,
    /// Also merge vertices closer than this distance (mesh units) after reading, for triangle
    /// soups written with rounding [default: none; STL is always welded by exact equality].
    #[arg(long, global = true, value_name = "TOL")]
    weld: Option<f64>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Counts, bounding box, edge lengths and every validation finding of a mesh.
    Info(info::InfoArgs),
    /// The smallest eigenvalues of the unit-area Laplace-Beltrami operator.
    Spectrum(spectrum_cmd::SpectrumArgs),
    /// Each vertex's heat retention level and value, as a PLY for MeshLab.
    Heat(heat_cmd::HeatArgs),
    /// Recognize protrusions and pockets and write the report (report-v1 JSON).
    Recognize(recognize_cmd::RecognizeArgs),
    /// Print every parameter with its default (or the value the flags give) as JSON.
    Params(params_args::ParamsArgs),
    /// Recognize every mesh under folders, files or patterns into a feature index (SQLite,
    /// index-v1), in parallel; a rerun skips what is indexed.
    Batch(batch_cmd::BatchArgs),
    /// Features of a feature index that answer a question (`--kind pocket --through --radius
    /// 3.9..4.1 --min-height 20`), as a table or JSON.
    Find(find_cmd::FindArgs),
    /// The indexed parts ranked by how alike their features are to a part's (pose, numbering
    /// and meshing do not count).
    Similar(similar_cmd::SimilarArgs),
}

fn main() -> ExitCode {
    // A bug must still end with one line, not a backtrace over the user's terminal.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!(
            "shape-terra: internal error{at}: {} (please report it)",
            msg.replace('\n', " ")
        );
    }));
    let cli = Cli::parse();
    let _ = common::WELD.set(cli.weld);
    let mut progress = progress_bars::Bars::new(cli.quiet);
    let result = match &cli.command {
        Command::Info(a) => info::run(a),
        Command::Spectrum(a) => spectrum_cmd::run(a, &mut progress),
        Command::Heat(a) => heat_cmd::run(a, &mut progress),
        Command::Recognize(a) => recognize_cmd::run(a, &mut progress),
        Command::Params(a) => params_args::run(a),
        Command::Batch(a) => batch_cmd::run(a, cli.quiet),
        Command::Find(a) => find_cmd::run(a),
        Command::Similar(a) => similar_cmd::run(a),
    };
    drop(progress);
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let line = e.to_string().replace(['\n', '\r'], " ");
            eprintln!("shape-terra: error: {line}");
            ExitCode::FAILURE
        }
    }
}
