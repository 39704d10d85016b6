//! The feature index (`shared/spec/index-v1.md`): its schema, opening it, and writing one part
//! with its features in one transaction; a part's row as JSON, for a row recognized in one
//! process (a Dask worker) and written by another.
//!
//! The database runs in WAL mode with `synchronous = NORMAL`: a commit is in the log when
//! `COMMIT` returns, so a killed process (`kill -9`) loses nothing committed and leaves no half
//! part (SQLite rolls back what was not committed when the database is next opened); a power
//! cut may lose the last commits, never the database's consistency. Readers (`find`, `similar`,
//! the batch's own workers checking what is indexed) do not block the writer.

use super::Error;
use crate::Report;
use rusqlite::{Connection, OpenFlags, OptionalExtension, params};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Duration;

/// The schema of index-v1 as the spec gives it, with the columns added since (the spec allows
/// adding columns; [`ADDED_FEATURE_COLUMNS`]).
pub const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS parts (
  id        INTEGER PRIMARY KEY,
  path      TEXT NOT NULL,
  sha256    TEXT NOT NULL UNIQUE,
  status    TEXT NOT NULL,
  error     TEXT,
  vertices  INTEGER, faces INTEGER,
  units     TEXT,
  features  INTEGER,
  seconds   REAL,
  report    TEXT
);
CREATE TABLE IF NOT EXISTS features (
  part_id   INTEGER NOT NULL REFERENCES parts(id),
  feature   INTEGER NOT NULL,
  kind      TEXT NOT NULL,
  through   INTEGER NOT NULL,
  dx REAL, dy REAL, dz REAL,
  height    REAL,
  shape     TEXT,
  area      REAL,
  dimensions TEXT,
  confidence REAL,
  class     TEXT,
  open_ends INTEGER,
  hole_type TEXT,
  PRIMARY KEY (part_id, feature)
);
";

/// Columns of `features` added after index-v1's first schema, with their SQL type: report-v1's
/// machining fields (`class`, `open_ends`, `hole.type`), NULL where the report lacks them. A
/// database written before them still opens: [`open_write`] adds them (its old rows NULL,
/// which is what their reports, written before these fields existed, hold), and a reader
/// asks [`has_machining_columns`] before using them.
pub const ADDED_FEATURE_COLUMNS: [(&str, &str); 3] = [
    ("class", "TEXT"),
    ("open_ends", "INTEGER"),
    ("hole_type", "TEXT"),
];

/// The columns each table must have (a foreign database is refused, not altered; the
/// columns added since, [`ADDED_FEATURE_COLUMNS`], are not required).
const PARTS_COLUMNS: [&str; 11] = [
    "id", "path", "sha256", "status", "error", "vertices", "faces", "units", "features", "seconds",
    "report",
];
const FEATURES_COLUMNS: [&str; 12] = [
    "part_id",
    "feature",
    "kind",
    "through",
    "dx",
    "dy",
    "dz",
    "height",
    "shape",
    "area",
    "dimensions",
    "confidence",
];

/// A database error naming the file.
pub fn db_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Db {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn configure(conn: &Connection, path: &Path) -> Result<(), Error> {
    conn.busy_timeout(Duration::from_secs(30))
        .map_err(|e| db_error(path, e))?;
    Ok(())
}

/// Opens (creating it if need be) the index for writing: WAL, the schema, the columns checked.
pub fn open_write(path: &Path) -> Result<Connection, Error> {
    let conn = Connection::open(path).map_err(|e| db_error(path, e))?;
    configure(&conn, path)?;
    conn.pragma_update(None, "journal_mode", "WAL")
        .map_err(|e| db_error(path, e))?;
    conn.pragma_update(None, "synchronous", "NORMAL")
        .map_err(|e| db_error(path, e))?;
    conn.pragma_update(None, "foreign_keys", "ON")
        .map_err(|e| db_error(path, e))?;
    conn.execute_batch(SCHEMA).map_err(|e| db_error(path, e))?;
    check_columns(&conn, path)?;
    let have = columns(&conn, path, "features")?;
    for (name, ty) in ADDED_FEATURE_COLUMNS {
        if !have.iter().any(|h| h == name) {
            conn.execute_batch(&format!("ALTER TABLE features ADD COLUMN {name} {ty}"))
                .map_err(|e| db_error(path, e))?;
        }
    }
    Ok(conn)
}

/// Whether the index's `features` table has the columns added for report-v1's machining
/// fields ([`ADDED_FEATURE_COLUMNS`]): false for a database written before them and opened
/// read-only since, whose features then have no class, open ends or hole type.
pub fn has_machining_columns(conn: &Connection, path: &Path) -> Result<bool, Error> {
    let have = columns(conn, path, "features")?;
    Ok(ADDED_FEATURE_COLUMNS
        .iter()
        .all(|(name, _)| have.iter().any(|h| h == name)))
}

/// The column names of `table` (empty when there is no such table).
fn columns(conn: &Connection, path: &Path, table: &str) -> Result<Vec<String>, Error> {
    let mut stmt = conn
        .prepare(&format!("SELECT name FROM pragma_table_info('{table}')"))
        .map_err(|e| db_error(path, e))?;
    stmt.query_map([], |r| r.get(0))
        .and_then(|rows| rows.collect())
        .map_err(|e| db_error(path, e))
}

/// Opens an existing index for reading.
pub fn open_read(path: &Path) -> Result<Connection, Error> {
    if !path.exists() {
        return Err(db_error(path, "no such file"));
    }
    let conn = Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(|e| db_error(path, e))?;
    configure(&conn, path)?;
    check_columns(&conn, path)?;
    Ok(conn)
}

fn check_columns(conn: &Connection, path: &Path) -> Result<(), Error> {
    for (table, want) in [
        ("parts", &PARTS_COLUMNS[..]),
        ("features", &FEATURES_COLUMNS[..]),
    ] {
        let have = columns(conn, path, table)?;
        if have.is_empty() {
            return Err(db_error(
                path,
                format!("not a feature index (index-v1): no table `{table}`"),
            ));
        }
        if let Some(missing) = want.iter().find(|c| !have.iter().any(|h| h == *c)) {
            return Err(db_error(
                path,
                format!(
                    "not a feature index (index-v1): table `{table}` has no column `{missing}`"
                ),
            ));
        }
    }
    Ok(())
}

/// Whether a part with these bytes is indexed.
pub fn is_indexed(conn: &Connection, sha256: &str) -> rusqlite::Result<bool> {
    conn.query_row(
        "SELECT 1 FROM parts WHERE sha256 = ?1",
        [sha256],
        |_| Ok(()),
    )
    .optional()
    .map(|o| o.is_some())
}

/// What one part gave.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Recognized.
    Ok(Box<Report>),
    /// Failed, with its one-line message.
    Error(String),
}

/// One part to write.
#[derive(Debug, Clone, PartialEq)]
pub struct PartRow {
    /// The path as the index records it.
    pub path: String,
    /// Hex SHA-256 of the file's bytes.
    pub sha256: String,
    /// Wall time of the recognition.
    pub seconds: f64,
    /// The report or the error.
    pub outcome: Outcome,
}

/// A [`PartRow`] as JSON: `{"path", "sha256", "seconds", "status": "ok" | "error", "error",
/// "report"}`, `error` null when ok, `report` (report-v1) null on error.
#[derive(Serialize, Deserialize)]
struct PartJson {
    path: String,
    sha256: String,
    seconds: f64,
    status: String,
    error: Option<String>,
    report: Option<Box<Report>>,
}

impl PartRow {
    /// The row as one JSON object (see [`PartRow::from_json`]), to carry it between processes.
    pub fn to_json(&self) -> String {
        let (status, error, report) = match &self.outcome {
            Outcome::Ok(r) => ("ok", None, Some(r.clone())),
            Outcome::Error(m) => ("error", Some(m.clone()), None),
        };
        let j = PartJson {
            path: self.path.clone(),
            sha256: self.sha256.clone(),
            seconds: self.seconds,
            status: status.into(),
            error,
            report,
        };
        serde_json::to_string(&j).expect("a part row serializes")
    }

    /// The row that [`PartRow::to_json`] wrote. Floating-point values come back bit for bit
    /// (serde_json's `float_roundtrip`), so the index holds the same numbers whichever process
    /// recognized the part. Refuses a row without a 64-digit hex `sha256`, with an unknown
    /// `status`, or whose `report`/`error` does not match it.
    pub fn from_json(text: &str) -> Result<PartRow, String> {
        let j: PartJson = serde_json::from_str(text).map_err(|e| format!("not a part row: {e}"))?;
        if j.sha256.len() != 64 || !j.sha256.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(format!(
                "not a part row: `sha256` must be 64 hex digits, got {:?}",
                j.sha256
            ));
        }
        let outcome = match (j.status.as_str(), j.report, j.error) {
            ("ok", Some(r), None) => Outcome::Ok(r),
            ("error", None, Some(m)) => Outcome::Error(m.replace(['\n', '\r'], " ")),
            (s, _, _) => {
                return Err(format!(
                    "not a part row: status {s:?} needs `report` (ok) or `error` (error), and only it"
                ));
            }
        };
        Ok(PartRow {
            path: j.path,
            sha256: j.sha256,
            seconds: j.seconds,
            outcome,
        })
    }
}

/// Writes a part and its features in one transaction. Returns false (and writes nothing) when
/// a part with the same bytes is already indexed.
pub fn insert_part(conn: &mut Connection, row: &PartRow) -> rusqlite::Result<bool> {
    let tx = conn.transaction()?;
    let inserted = match &row.outcome {
        Outcome::Error(message) => tx.execute(
            "INSERT INTO parts (path, sha256, status, error, seconds) VALUES (?1, ?2, 'error', ?3, ?4)
             ON CONFLICT(sha256) DO NOTHING",
            params![row.path, row.sha256, message, row.seconds],
        )?,
        Outcome::Ok(report) => {
            let json = serde_json::to_string(report.as_ref()).expect("a report serializes");
            tx.execute(
                "INSERT INTO parts (path, sha256, status, vertices, faces, units, features, seconds, report)
                 VALUES (?1, ?2, 'ok', ?3, ?4, ?5, ?6, ?7, ?8)
                 ON CONFLICT(sha256) DO NOTHING",
                params![
                    row.path,
                    row.sha256,
                    report.input.vertices as i64,
                    report.input.faces as i64,
                    report.input.units,
                    report.features.len() as i64,
                    row.seconds,
                    json
                ],
            )?
        }
    };
    if inserted == 0 {
        return Ok(false); // the transaction rolls back on drop
    }
    if let Outcome::Ok(report) = &row.outcome {
        let part_id = tx.last_insert_rowid();
        let mut stmt = tx.prepare(
            "INSERT INTO features (part_id, feature, kind, through, dx, dy, dz, height, shape, area, dimensions, confidence,
                                   class, open_ends, hole_type)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)",
        )?;
        for f in &report.features {
            let dims = serde_json::to_string(&f.cross_section.dimensions).unwrap_or_default();
            // The hole type as the report writes it (serde names it, nowhere else).
            let hole_type = f.hole.as_ref().map(|h| {
                serde_json::to_value(h.hole_type)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default()
            });
            stmt.execute(params![
                part_id,
                f.id as i64,
                f.kind.as_str(),
                f.through as i64,
                f.direction[0],
                f.direction[1],
                f.direction[2],
                f.height,
                f.cross_section.shape,
                f.cross_section.area,
                dims,
                f.confidence,
                f.class.map(|c| c.as_str()),
                f.open_ends.map(i64::from),
                hole_type
            ])?;
        }
        drop(stmt);
    }
    tx.commit()?;
    Ok(true)
}

/// Deletes the parts recorded as failed (they have no features), so that a run retries them.
pub fn delete_errors(conn: &Connection) -> rusqlite::Result<usize> {
    conn.execute("DELETE FROM parts WHERE status = 'error'", [])
}

/// The warning of a run whose parameters differ from those of the parts indexed before.
pub const PARAMS_DIFFER: &str =
    "parts indexed before used other parameters; those are skipped, not recognized again";

/// Whether the parts indexed before (the first one with a report) were recognized with other
/// parameters than `params`, the solver's `threads` and the region aside (they do not change
/// what is found): a run then skips them without recognizing them again, and says so.
pub fn params_differ(conn: &Connection, params: &crate::Params) -> rusqlite::Result<bool> {
    let Some(mut before) = indexed_params(conn)? else {
        return Ok(false);
    };
    let mut now = params.to_json();
    for m in [&mut now, &mut before] {
        m.remove("threads");
        m.remove("region_vertices");
    }
    Ok(now != before)
}

/// The parameters of one part indexed with a report, if any (to warn when a run's differ).
pub fn indexed_params(
    conn: &Connection,
) -> rusqlite::Result<Option<serde_json::Map<String, serde_json::Value>>> {
    let text: Option<String> = conn
        .query_row(
            "SELECT report FROM parts WHERE status = 'ok' AND report IS NOT NULL ORDER BY id LIMIT 1",
            [],
            |r| r.get(0),
        )
        .optional()?;
    Ok(text.and_then(|t| {
        serde_json::from_str::<serde_json::Value>(&t)
            .ok()
            .and_then(|v| v.get("params").and_then(|p| p.as_object().cloned()))
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first index-v1 schema, before the machining columns.
    const FIRST_SCHEMA: &str = "
    CREATE TABLE parts (id INTEGER PRIMARY KEY, path TEXT NOT NULL, sha256 TEXT NOT NULL UNIQUE,
      status TEXT NOT NULL, error TEXT, vertices INTEGER, faces INTEGER, units TEXT,
      features INTEGER, seconds REAL, report TEXT);
    CREATE TABLE features (part_id INTEGER NOT NULL REFERENCES parts(id),
      feature INTEGER NOT NULL, kind TEXT NOT NULL, through INTEGER NOT NULL,
      dx REAL, dy REAL, dz REAL, height REAL, shape TEXT, area REAL, dimensions TEXT,
      confidence REAL, PRIMARY KEY (part_id, feature));
    INSERT INTO parts (path, sha256, status) VALUES ('old.stl', 'aa', 'ok');
    INSERT INTO features (part_id, feature, kind, through) VALUES (1, 0, 'pocket', 1);
    ";

    /// A one-feature report whose feature is a counterbored hole, class and open ends set.
    fn report_with_class() -> Report {
        serde_json::from_value(serde_json::json!({
            "schema": "shape-terra/report/v1",
            "input": {"path": "new.stl", "vertices": 3, "faces": 1, "units": "mm"},
            "params": {}, "leftover": [], "timings_ms": {},
            "features": [{
                "id": 0, "kind": "pocket", "through": true, "direction": [0, 0, 1],
                "height": 8.0, "centroid": [0, 0, 0], "base_point": [0, 0, 0],
                "cross_section": {"shape": "circle", "area": 28.3,
                                  "dimensions": {"radius": 3.0}, "outline": []},
                "vertices": [0, 1, 2], "confidence": 0.9, "class": "hole", "open_ends": 2,
                "hole": {"type": "counterbore", "diameter": 6.0, "depth": 8.0,
                         "bottom": "through"}
            }]
        }))
        .unwrap()
    }

    fn row(report: Report) -> PartRow {
        PartRow {
            path: "new.stl".into(),
            sha256: "b".repeat(64),
            seconds: 0.1,
            outcome: Outcome::Ok(Box::new(report)),
        }
    }

    #[test]
    fn an_index_without_the_machining_columns_opens_and_gains_them_on_writing() {
        let dir = std::env::temp_dir().join(format!("st-index-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("old.db");
        let _ = std::fs::remove_file(&path);
        Connection::open(&path)
            .unwrap()
            .execute_batch(FIRST_SCHEMA)
            .unwrap();
        // Read-only, it is not altered and says it lacks the columns.
        let conn = open_read(&path).unwrap();
        assert!(!has_machining_columns(&conn, &path).unwrap());
        drop(conn);
        let mut conn = open_write(&path).unwrap();
        assert!(has_machining_columns(&conn, &path).unwrap());
        assert!(insert_part(&mut conn, &row(report_with_class())).unwrap());
        /// A feature row's path, class, open ends and hole type.
        type Row = (String, Option<String>, Option<i64>, Option<String>);
        let rows: Vec<Row> = conn
            .prepare(
                "SELECT p.path, f.class, f.open_ends, f.hole_type FROM features f
                 JOIN parts p ON p.id = f.part_id ORDER BY p.id",
            )
            .unwrap()
            .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))
            .unwrap()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(
            rows,
            vec![
                ("old.stl".into(), None, None, None),
                (
                    "new.stl".into(),
                    Some("hole".into()),
                    Some(2),
                    Some("counterbore".into())
                ),
            ]
        );
        drop(conn);
        // Opening again adds nothing twice.
        assert!(open_write(&path).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_feature_without_the_machining_fields_gets_nulls() {
        let conn_path = Path::new(":memory:");
        let mut conn = open_write(conn_path).unwrap();
        let mut r = report_with_class();
        let f = &mut r.features[0];
        (f.class, f.open_ends, f.hole) = (None, None, None);
        assert!(insert_part(&mut conn, &row(r)).unwrap());
        let got: (Option<String>, Option<i64>, Option<String>) = conn
            .query_row(
                "SELECT class, open_ends, hole_type FROM features",
                [],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
            )
            .unwrap();
        assert_eq!(got, (None, None, None));
    }
}
