//! `shape-terra similar`: the indexed parts ranked by how alike their features are to a part's
//! (`shape_terra::similar`: invariant to pose, numbering and meshing).

use crate::common::{CliError, print_stdout, read_options};
use crate::common::{db_error, input_error};
use crate::find_cmd::round;
use crate::params_args::ParamArgs;
use rusqlite::OptionalExtension;
use shape_terra::Report;
use shape_terra::index::db::open_read;
use shape_terra::index::sha256_file;
use shape_terra::similar::Signature;
use std::path::{Path, PathBuf};

/// Arguments of `similar`.
#[derive(Debug, clap::Args)]
pub struct SimilarArgs {
    /// The feature index (written by `shape-terra batch`).
    pub db: PathBuf,
    /// The part to compare with: a path as the index records it, or a mesh file (looked up by
    /// its bytes, recognized with the parameter flags when it is not indexed).
    pub part: String,
    /// How many parts to list.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
    /// List the part itself too (at distance 0).
    #[arg(long)]
    pub include_self: bool,
    /// Print JSON (an array of objects, nearest first) instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub params: ParamArgs,
    /// With a mesh file that is not indexed: skip the heat stages (same features, faster).
    #[arg(long)]
    pub skip_heat: bool,
}

fn parse_report(db: &Path, id: i64, text: &str) -> Result<Report, CliError> {
    serde_json::from_str(text).map_err(|e| {
        db_error(
            db,
            format!("part {id}: the stored report does not read: {e}"),
        )
    })
}

/// The query's signature and its row id when it is indexed.
fn query(
    args: &SimilarArgs,
    conn: &rusqlite::Connection,
) -> Result<(Signature, Option<i64>), CliError> {
    let err = |e: rusqlite::Error| db_error(&args.db, e);
    let by =
        |column: &str, value: &str| -> Result<Option<(i64, String, Option<String>)>, CliError> {
            conn.query_row(
                &format!(
                    "SELECT id, status, report FROM parts WHERE {column} = ?1 ORDER BY id LIMIT 1"
                ),
                [value],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
            )
            .optional()
            .map_err(err)
        };
    let path = Path::new(&args.part);
    let mut found = by("path", &args.part)?;
    if found.is_none() && path.is_file() {
        let sha = sha256_file(path).map_err(|e| input_error(path, e))?;
        found = by("sha256", &sha)?;
        if found.is_none() {
            let mut params = shape_terra::Params::default();
            args.params.apply(&mut params)?;
            params.skip_heat = args.skip_heat;
            let report = shape_terra::pipeline::recognize_file_with(
                path,
                &read_options(),
                &params,
                &mut shape_terra::pipeline::Silent,
            )
            .map_err(|e| CliError::from_pipeline(path, e))?;
            return Ok((Signature::from_report(&report), None));
        }
    }
    match found {
        None => Err(input_error(
            path,
            format!("not in {} and not a mesh file", args.db.display()),
        )),
        Some((id, status, report)) => match (status.as_str(), report) {
            ("ok", Some(text)) => Ok((
                Signature::from_report(&parse_report(&args.db, id, &text)?),
                Some(id),
            )),
            _ => Err(input_error(
                path,
                "indexed as failed: no features to compare",
            )),
        },
    }
}

/// Runs `similar`.
pub fn run(args: &SimilarArgs) -> Result<(), CliError> {
    let conn = open_read(&args.db)?;
    let err = |e: rusqlite::Error| db_error(&args.db, e);
    let (sig, self_id) = query(args, &conn)?;
    let mut stmt = conn
        .prepare("SELECT id, path, report FROM parts WHERE status = 'ok' AND report IS NOT NULL")
        .map_err(err)?;
    let mut rows = stmt.query([]).map_err(err)?;
    // (distance, path, id, features): one small entry per part, the reports parsed one at a time.
    let mut ranked: Vec<(f64, String, i64, usize)> = Vec::new();
    while let Some(r) = rows.next().map_err(err)? {
        let id: i64 = r.get(0).map_err(err)?;
        if Some(id) == self_id && !args.include_self {
            continue;
        }
        let path: String = r.get(1).map_err(err)?;
        let text: String = r.get(2).map_err(err)?;
        let report = parse_report(&args.db, id, &text)?;
        let d = sig.distance(&Signature::from_report(&report));
        ranked.push((d, path, id, report.features.len()));
    }
    ranked.sort_by(|a, b| {
        a.0.total_cmp(&b.0)
            .then_with(|| a.1.cmp(&b.1))
            .then(a.2.cmp(&b.2))
    });
    ranked.truncate(args.top);
    if args.json {
        let v: Vec<_> = ranked
            .iter()
            .enumerate()
            .map(|(i, (d, path, id, n))| {
                serde_json::json!({"rank": i + 1, "distance": d, "part_id": id, "path": path, "features": n})
            })
            .collect();
        return print_stdout(&format!("{}\n", serde_json::Value::Array(v)));
    }
    let mut out = String::from("rank  distance  features  path\n");
    for (i, (d, path, _, n)) in ranked.iter().enumerate() {
        out += &format!("{:<4}  {:<8}  {:<8}  {path}\n", i + 1, round(*d), n);
    }
    print_stdout(&out)
}
