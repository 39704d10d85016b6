//! `shape-terra find`: the common questions to a feature index (index-v1) as flags, answered
//! as a table or JSON. Every flag narrows the features; `--parts` groups them by part,
//! `--errors` lists the parts that failed instead.

use crate::common::db_error;
use crate::common::{CliError, print_stdout};
use rusqlite::types::Value;
use shape_terra::index::db::{has_machining_columns, open_read};
use shape_terra::report::FeatureClass;
use std::path::PathBuf;

/// A `--class` value: one of report-v1's classes, else a message listing them all.
fn parse_class(s: &str) -> Result<FeatureClass, String> {
    FeatureClass::parse(s).ok_or_else(|| {
        let names: Vec<&str> = FeatureClass::ALL.iter().map(|c| c.as_str()).collect();
        format!("{s:?} is not a class; one of: {}", names.join(", "))
    })
}

/// A closed range of values; `A..B`, `A..`, `..B`, or `A` for `A` within 1%.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower bound (inclusive).
    pub min: f64,
    /// Upper bound (inclusive).
    pub max: f64,
}

impl std::str::FromStr for Range {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let num = |t: &str, default: f64| -> Result<f64, String> {
            let t = t.trim();
            if t.is_empty() {
                return Ok(default);
            }
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{t:?} is not a number (ranges read A..B, A.., ..B or A)"))
        };
        let r = match s.split_once("..") {
            Some((a, b)) => Range {
                min: num(a, f64::NEG_INFINITY)?,
                max: num(b, f64::INFINITY)?,
            },
            None => {
                let v = num(s, f64::NAN)?;
                if v.is_nan() {
                    return Err("empty range".into());
                }
                let tol = 0.01 * v.abs();
                Range {
                    min: v - tol,
                    max: v + tol,
                }
            }
        };
        if r.min > r.max {
            return Err(format!("{s:?}: the lower bound exceeds the upper"));
        }
        Ok(r)
    }
}

/// `NAME=RANGE` for `--dim`.
#[derive(Debug, Clone)]
pub struct DimRange {
    name: String,
    range: Range,
}

impl std::str::FromStr for DimRange {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (name, range) = s
            .split_once('=')
            .ok_or_else(|| format!("{s:?}: expected NAME=RANGE, e.g. width=5..6"))?;
        let name = name.trim();
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(format!("{name:?} is not a dimension name"));
        }
        Ok(DimRange {
            name: name.to_string(),
            range: range.parse()?,
        })
    }
}

/// A direction `X,Y,Z`.
#[derive(Debug, Clone, Copy)]
pub struct Direction(pub [f64; 3]);

impl std::str::FromStr for Direction {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let v: Vec<f64> = s
            .split(',')
            .map(|t| {
                t.trim()
                    .parse::<f64>()
                    .map_err(|_| format!("{t:?} is not a number"))
            })
            .collect::<Result<_, _>>()?;
        let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if v.len() != 3 || !(n > 0.0) || !n.is_finite() {
            return Err(format!("{s:?}: expected three numbers X,Y,Z, not all zero"));
        }
        Ok(Direction([v[0] / n, v[1] / n, v[2] / n]))
    }
}

/// Arguments of `find`.
#[derive(Debug, clap::Args)]
pub struct FindArgs {
    /// The feature index (written by `shape-terra batch`).
    pub db: PathBuf,
    /// Only features of this kind: `pocket` or `protrusion`.
    #[arg(long)]
    pub kind: Option<String>,
    /// Only features of this machining class (report-v1 `class`): hole, passage, pocket, slot,
    /// step, groove, boss, pad, rib, dimple, bump, chamfer, fillet, other.
    #[arg(long, value_name = "NAME", value_parser = parse_class)]
    pub class: Option<FeatureClass>,
    /// Only slots and steps with this many ends open through the stock (0, 1 or 2).
    #[arg(long, value_name = "N")]
    pub open_ends: Option<u8>,
    /// Only features that go through (through holes).
    #[arg(long, conflicts_with = "blind")]
    pub through: bool,
    /// Only features that do not go through.
    #[arg(long)]
    pub blind: bool,
    /// Only profiles of this shape: circle, rectangle, hexagon, slot, polygon, L, other.
    #[arg(long)]
    pub shape: Option<String>,
    /// Profile radius in this range (A..B, A.., ..B, or A for A within 1%).
    #[arg(long, value_name = "RANGE")]
    pub radius: Option<Range>,
    /// Profile width in this range.
    #[arg(long, value_name = "RANGE")]
    pub width: Option<Range>,
    /// Profile length in this range.
    #[arg(long, value_name = "RANGE")]
    pub length: Option<Range>,
    /// Any profile dimension by name in a range, e.g. `--dim sides=5` (repeatable).
    #[arg(long, value_name = "NAME=RANGE")]
    pub dim: Vec<DimRange>,
    /// Height or depth in this range.
    #[arg(long, value_name = "RANGE")]
    pub height: Option<Range>,
    /// Height or depth at least this.
    #[arg(long, value_name = "H")]
    pub min_height: Option<f64>,
    /// Height or depth at most this.
    #[arg(long, value_name = "H")]
    pub max_height: Option<f64>,
    /// Profile area in this range.
    #[arg(long, value_name = "RANGE")]
    pub area: Option<Range>,
    /// Confidence at least this.
    #[arg(long, value_name = "C")]
    pub min_confidence: Option<f64>,
    /// Direction within `--angle` of this one (X,Y,Z; either sign for through features).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub direction: Option<Direction>,
    /// Tolerance of `--direction`, in degrees.
    #[arg(long, value_name = "DEG", default_value_t = 5.0)]
    pub angle: f64,
    /// Only parts whose path contains this text.
    #[arg(long, value_name = "TEXT")]
    pub path: Option<String>,
    /// One line per part with at least `--min-count` matching features, not one per feature.
    #[arg(long)]
    pub parts: bool,
    /// With `--parts`: at least this many matching features.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub min_count: u64,
    /// List the parts that failed, with their error, instead.
    #[arg(long)]
    pub errors: bool,
    /// Print JSON (an array of objects) instead of a table.
    #[arg(long)]
    pub json: bool,
}

impl FindArgs {
    /// The WHERE clause over `features f JOIN parts p` and its values.
    fn filter(&self) -> (String, Vec<Value>) {
        let mut clauses = vec!["p.status = 'ok'".to_string()];
        let mut values: Vec<Value> = Vec::new();
        let mut push = |clause: String, v: Vec<Value>| {
            clauses.push(clause);
            values.extend(v);
        };
        if let Some(k) = &self.kind {
            push("f.kind = ?".into(), vec![Value::Text(k.clone())]);
        }
        if let Some(c) = self.class {
            push("f.class = ?".into(), vec![Value::Text(c.as_str().into())]);
        }
        if let Some(n) = self.open_ends {
            push("f.open_ends = ?".into(), vec![Value::Integer(n.into())]);
        }
        if self.through {
            push("f.through = 1".into(), vec![]);
        }
        if self.blind {
            push("f.through = 0".into(), vec![]);
        }
        if let Some(s) = &self.shape {
            push("f.shape = ?".into(), vec![Value::Text(s.clone())]);
        }
        let mut range = |expr: String, r: &Range| {
            if r.min.is_finite() {
                push(format!("{expr} >= ?"), vec![Value::Real(r.min)]);
            }
            if r.max.is_finite() {
                push(format!("{expr} <= ?"), vec![Value::Real(r.max)]);
            }
            if !r.min.is_finite() && !r.max.is_finite() {
                push(format!("{expr} IS NOT NULL"), vec![]);
            }
        };
        let dim = |name: &str| format!("json_extract(f.dimensions, '$.{name}')");
        for (name, r) in [
            ("radius", &self.radius),
            ("width", &self.width),
            ("length", &self.length),
        ] {
            if let Some(r) = r {
                range(dim(name), r);
            }
        }
        for d in &self.dim {
            range(dim(&d.name), &d.range);
        }
        if let Some(r) = &self.height {
            range("f.height".into(), r);
        }
        let (lo, hi) = (
            self.min_height.unwrap_or(f64::NEG_INFINITY),
            self.max_height.unwrap_or(f64::INFINITY),
        );
        if lo.is_finite() || hi.is_finite() {
            range("f.height".into(), &Range { min: lo, max: hi });
        }
        if let Some(r) = &self.area {
            range("f.area".into(), r);
        }
        if let Some(c) = self.min_confidence {
            range(
                "f.confidence".into(),
                &Range {
                    min: c,
                    max: f64::INFINITY,
                },
            );
        }
        if let Some(Direction(d)) = self.direction {
            let cos = self.angle.to_radians().cos();
            let dot = "(f.dx * ? + f.dy * ? + f.dz * ?)";
            let v = || d.iter().map(|&x| Value::Real(x)).collect::<Vec<_>>();
            let mut vals = v();
            vals.extend(v());
            vals.push(Value::Real(cos));
            push(
                format!("(CASE WHEN f.through = 1 THEN abs({dot}) ELSE {dot} END) >= ?"),
                vals,
            );
        }
        if let Some(t) = &self.path {
            push("instr(p.path, ?) > 0".into(), vec![Value::Text(t.clone())]);
        }
        (clauses.join(" AND "), values)
    }
}

/// Prints rows as a table with a header, columns padded to their widest cell.
fn print_table(header: &[&str], rows: &[Vec<String>]) -> Result<(), CliError> {
    let mut width: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for r in rows {
        for (w, c) in width.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: Vec<&str>| {
        let mut s = String::new();
        for (i, (c, w)) in cells.iter().zip(&width).enumerate() {
            if i + 1 == cells.len() {
                s += c;
            } else {
                s += &format!("{c:<w$}  ");
            }
        }
        s.trim_end().to_string() + "\n"
    };
    let mut out = line(header.to_vec());
    for r in rows {
        out += &line(r.iter().map(String::as_str).collect());
    }
    print_stdout(&out)
}

/// The class as the table shows it: `hole (counterbore)` for a hole with its type, `slot (2
/// open ends)` with its open ends, `-` when the index has none.
fn class_text(class: Option<&str>, hole_type: Option<&str>, open_ends: Option<i64>) -> String {
    match (class, hole_type, open_ends) {
        (None, _, _) => "-".into(),
        (Some(c), Some(t), _) => format!("{c} ({t})"),
        (Some(c), None, Some(n)) => format!("{c} ({n} open end{})", if n == 1 { "" } else { "s" }),
        (Some(c), None, None) => c.into(),
    }
}

/// `radius=4 width=5.5`, rounded for reading.
fn show_dims(json: &str) -> String {
    let m: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(json).unwrap_or_default();
    m.iter()
        .map(|(k, v)| format!("{k}={}", round(v.as_f64().unwrap_or(f64::NAN))))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A number as shown in tables: 4 decimals at most, no trailing zeros.
pub fn round(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Runs `find`.
pub fn run(args: &FindArgs) -> Result<(), CliError> {
    let conn = open_read(&args.db)?;
    let err = |e: rusqlite::Error| db_error(&args.db, e);
    if args.errors {
        let mut stmt = conn
            .prepare(
                "SELECT id, path, error FROM parts WHERE status = 'error'
                 AND (?1 IS NULL OR instr(path, ?1) > 0) ORDER BY path, id",
            )
            .map_err(err)?;
        let rows: Vec<(i64, String, String)> = stmt
            .query_map([&args.path], |r| {
                Ok((
                    r.get(0)?,
                    r.get(1)?,
                    r.get::<_, Option<String>>(2)?.unwrap_or_default(),
                ))
            })
            .and_then(|r| r.collect())
            .map_err(err)?;
        if args.json {
            let v: Vec<_> = rows
                .iter()
                .map(|(id, path, e)| serde_json::json!({"part_id": id, "path": path, "error": e}))
                .collect();
            return print_stdout(&format!("{}\n", serde_json::Value::Array(v)));
        }
        let table: Vec<Vec<String>> = rows.into_iter().map(|(_, p, e)| vec![p, e]).collect();
        return print_table(&["path", "error"], &table);
    }
    let (clause, values) = args.filter();
    // An index written before the machining columns (opened read-only, so not altered) reads
    // as one whose features have none: its reports predate those fields.
    let features = if has_machining_columns(&conn, &args.db)? {
        "features"
    } else {
        "(SELECT *, NULL AS class, NULL AS open_ends, NULL AS hole_type FROM features)"
    };
    if args.parts {
        let sql = format!(
            "SELECT p.id, p.path, p.features, count(*) AS n FROM {features} f JOIN parts p ON p.id = f.part_id
             WHERE {clause} GROUP BY p.id HAVING n >= ? ORDER BY p.path, p.id"
        );
        let mut values = values;
        values.push(Value::Integer(args.min_count as i64));
        let mut stmt = conn.prepare(&sql).map_err(err)?;
        let rows: Vec<(i64, String, i64, i64)> = stmt
            .query_map(rusqlite::params_from_iter(values), |r| {
                Ok((
                    r.get(0)?,
                    r.get(1)?,
                    r.get::<_, Option<i64>>(2)?.unwrap_or(0),
                    r.get(3)?,
                ))
            })
            .and_then(|r| r.collect())
            .map_err(err)?;
        if args.json {
            let v: Vec<_> = rows
                .iter()
                .map(|(id, path, total, n)| {
                    serde_json::json!({"part_id": id, "path": path, "features": total, "matching": n})
                })
                .collect();
            return print_stdout(&format!("{}\n", serde_json::Value::Array(v)));
        }
        let table: Vec<Vec<String>> = rows
            .into_iter()
            .map(|(_, p, total, n)| vec![p, n.to_string(), total.to_string()])
            .collect();
        return print_table(&["path", "matching", "features"], &table);
    }
    let sql = format!(
        "SELECT p.id, p.path, f.feature, f.kind, f.through, f.dx, f.dy, f.dz, f.height, f.shape,
                f.area, f.dimensions, f.confidence, f.class, f.open_ends, f.hole_type
         FROM {features} f JOIN parts p ON p.id = f.part_id WHERE {clause}
         ORDER BY p.path, p.id, f.feature"
    );
    let mut stmt = conn.prepare(&sql).map_err(err)?;
    let mut rows = stmt
        .query(rusqlite::params_from_iter(values))
        .map_err(err)?;
    let mut json = Vec::new();
    let mut table = Vec::new();
    while let Some(r) = rows.next().map_err(err)? {
        let get_f = |i: usize| r.get::<_, Option<f64>>(i).map(|v| v.unwrap_or(f64::NAN));
        let (id, path, feature, kind, through): (i64, String, i64, String, i64) = (
            r.get(0).map_err(err)?,
            r.get(1).map_err(err)?,
            r.get(2).map_err(err)?,
            r.get(3).map_err(err)?,
            r.get(4).map_err(err)?,
        );
        let dir = [
            get_f(5).map_err(err)?,
            get_f(6).map_err(err)?,
            get_f(7).map_err(err)?,
        ];
        let height = get_f(8).map_err(err)?;
        let shape: String = r
            .get::<_, Option<String>>(9)
            .map_err(err)?
            .unwrap_or_default();
        let area = get_f(10).map_err(err)?;
        let dims: String = r
            .get::<_, Option<String>>(11)
            .map_err(err)?
            .unwrap_or_default();
        let confidence = get_f(12).map_err(err)?;
        let class: Option<String> = r.get(13).map_err(err)?;
        let open_ends: Option<i64> = r.get(14).map_err(err)?;
        let hole_type: Option<String> = r.get(15).map_err(err)?;
        if args.json {
            json.push(serde_json::json!({
                "part_id": id, "path": path, "feature": feature, "kind": kind,
                "through": through != 0, "direction": dir, "height": height, "shape": shape,
                "area": area,
                "dimensions": serde_json::from_str::<serde_json::Value>(&dims).unwrap_or_default(),
                "confidence": confidence, "class": class, "open_ends": open_ends,
                "hole_type": hole_type,
            }));
        } else {
            table.push(vec![
                path,
                feature.to_string(),
                kind,
                class_text(class.as_deref(), hole_type.as_deref(), open_ends),
                if through != 0 { "yes" } else { "no" }.to_string(),
                shape,
                show_dims(&dims),
                round(height),
                format!("{},{},{}", round(dir[0]), round(dir[1]), round(dir[2])),
                round(confidence),
            ]);
        }
    }
    if args.json {
        return print_stdout(&format!("{}\n", serde_json::Value::Array(json)));
    }
    print_table(
        &[
            "path",
            "feature",
            "kind",
            "class",
            "through",
            "shape",
            "dimensions",
            "height",
            "direction",
            "confidence",
        ],
        &table,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_read_as_documented() {
        let r: Range = "3.9..4.1".parse().unwrap();
        assert_eq!((r.min, r.max), (3.9, 4.1));
        let r: Range = "20..".parse().unwrap();
        assert_eq!((r.min, r.max), (20.0, f64::INFINITY));
        let r: Range = "..5".parse().unwrap();
        assert_eq!((r.min, r.max), (f64::NEG_INFINITY, 5.0));
        let r: Range = "4".parse().unwrap();
        assert!((r.min - 3.96).abs() < 1e-12 && (r.max - 4.04).abs() < 1e-12);
        assert!("5..4".parse::<Range>().is_err());
        assert!("x..4".parse::<Range>().is_err());
        assert!("".parse::<Range>().is_err());
        assert!("width=5..6".parse::<DimRange>().is_ok());
        assert!("wi'dth=5".parse::<DimRange>().is_err());
    }

    #[test]
    fn classes_parse_by_their_report_names_and_a_bad_one_lists_them() {
        for c in FeatureClass::ALL {
            assert_eq!(parse_class(c.as_str()), Ok(c));
        }
        let e = parse_class("holes").unwrap_err();
        assert!(e.contains("\"holes\" is not a class"), "{e}");
        assert!(
            FeatureClass::ALL.iter().all(|c| e.contains(c.as_str())),
            "{e}"
        );
        assert_eq!(
            class_text(Some("hole"), Some("counterbore"), None),
            "hole (counterbore)"
        );
        assert_eq!(
            class_text(Some("slot"), None, Some(2)),
            "slot (2 open ends)"
        );
        assert_eq!(class_text(Some("step"), None, Some(1)), "step (1 open end)");
        assert_eq!(class_text(None, None, None), "-");
    }
}
