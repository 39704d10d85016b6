//! Object File Format: a header keyword (`OFF`, or a variant with per-vertex colours `C`,
//! normals `N` or texture coordinates `ST`, such as `COFF`, `NOFF`, `CNOFF`, `STOFF`), the
//! counts `vertices faces edges`, one vertex per line, then one face per line as
//! `k i1 .. ik [colour]`. `#` starts a comment. Polygons are fanned from their first corner.
//! Four-dimensional (`4OFF`, `nOFF`) and binary OFF are refused.

use super::ParseError;
use super::text::{self, Lines};
use crate::mesh::Mesh;

/// Whether `word` is an OFF header keyword we read.
pub(crate) fn is_header(word: &str) -> bool {
    let Some(prefix) = word.strip_suffix("OFF") else {
        return false;
    };
    let prefix = prefix.strip_prefix("ST").unwrap_or(prefix);
    let prefix = prefix.strip_prefix('C').unwrap_or(prefix);
    let prefix = prefix.strip_prefix('N').unwrap_or(prefix);
    prefix.is_empty()
}

/// The next line that is not blank once its comment is removed, as text.
fn next_line<'a>(lines: &mut Lines<'a>) -> Result<Option<(usize, &'a str)>, ParseError> {
    for (no, raw) in lines.by_ref() {
        let line = text::utf8(no, text::strip_comment(raw, b'#'))?;
        if !line.trim().is_empty() {
            return Ok(Some((no, line)));
        }
    }
    Ok(None)
}

/// Parses an OFF file.
pub fn parse(bytes: &[u8]) -> Result<Mesh, ParseError> {
    let mut lines = Lines::new(bytes);
    let Some((no, first)) = next_line(&mut lines)? else {
        return Err(ParseError::whole("empty file"));
    };
    let mut tok = text::tokens(first);
    let word = tok.next().unwrap_or("");
    if !is_header(word) {
        let why = if word.ends_with("OFF") {
            format!(
                "'{}' (four-dimensional or unknown OFF variant) is not supported",
                text::clip(word)
            )
        } else {
            format!(
                "not an OFF file: expected 'OFF', found '{}'",
                text::clip(word)
            )
        };
        return Err(ParseError::line(no, why));
    }
    // The counts may follow the keyword on the same line.
    let mut counts_line = no;
    let mut rest: Vec<&str> = tok.collect();
    if rest.first() == Some(&"BINARY") {
        return Err(ParseError::line(no, "binary OFF is not supported"));
    }
    if rest.is_empty() {
        let Some((n, l)) = next_line(&mut lines)? else {
            return Err(ParseError::line(
                no,
                "the file ends before the vertex and face counts",
            ));
        };
        counts_line = n;
        rest = text::tokens(l).collect();
    }
    let mut it = rest.iter().copied();
    let nv = text::count(counts_line, it.next(), "vertex count")?;
    let nf = text::count(counts_line, it.next(), "face count")?;
    // The edge count is optional in practice and never used.
    if nv > u32::MAX as u64 {
        return Err(ParseError::line(
            counts_line,
            format!("{nv} vertices is more than this tool addresses (2^32 - 1)"),
        ));
    }
    // A vertex line takes at least 6 bytes ("0 0 0\n"), a face line 8 ("3 0 1 2\n").
    let need = nv as u128 * 6 + nf as u128 * 8;
    if need > bytes.len() as u128 {
        return Err(ParseError::line(
            counts_line,
            format!(
                "the header declares {nv} vertices and {nf} faces, more than the {} bytes of \
                 the file can hold",
                bytes.len()
            ),
        ));
    }
    let mut mesh = Mesh::default();
    mesh.positions.reserve(nv as usize);
    mesh.triangles.reserve(nf as usize);
    let ends = |lines: &Lines, what: &str, done: u64, of: u64| {
        ParseError::line(
            lines.last_line(),
            format!("the file ends after {done} of the {of} {what}"),
        )
    };
    for done in 0..nv {
        let Some((no, line)) = next_line(&mut lines)? else {
            return Err(ends(&lines, "vertices", done, nv));
        };
        let mut tok = text::tokens(line);
        let x = text::coordinate(no, tok.next(), "x coordinate")?;
        let y = text::coordinate(no, tok.next(), "y coordinate")?;
        let z = text::coordinate(no, tok.next(), "z coordinate")?;
        mesh.positions.push([x, y, z]);
    }
    let mut poly: Vec<u32> = Vec::with_capacity(8);
    for done in 0..nf {
        let Some((no, line)) = next_line(&mut lines)? else {
            return Err(ends(&lines, "faces", done, nf));
        };
        let mut tok = text::tokens(line);
        let k = text::count(no, tok.next(), "number of face vertices")?;
        if k < 3 {
            return Err(ParseError::line(
                no,
                format!("a face needs at least 3 vertices, this one has {k}"),
            ));
        }
        poly.clear();
        for _ in 0..k {
            let t = tok.next().ok_or_else(|| {
                ParseError::line(
                    no,
                    format!("the face declares {k} vertices but lists fewer"),
                )
            })?;
            let i: i64 = t.parse().map_err(|_| {
                ParseError::line(
                    no,
                    format!("vertex index '{}' is not an integer", text::clip(t)),
                )
            })?;
            if i < 0 || i as u64 >= nv {
                return Err(ParseError::line(
                    no,
                    format!("vertex index {i} is out of range (the file declares {nv} vertices)"),
                ));
            }
            poly.push(i as u32);
        }
        // Whatever follows (a colour) is ignored.
        for k in 1..poly.len() - 1 {
            mesh.triangles.push([poly[0], poly[k], poly[k + 1]]);
        }
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::Location;

    #[test]
    fn variants_comments_and_fans() {
        assert!(is_header("OFF") && is_header("COFF") && is_header("NOFF") && is_header("CNOFF"));
        assert!(is_header("STOFF") && !is_header("4OFF") && !is_header("nOFF"));
        let s = b"COFF # coloured\n# a comment\n4 1 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 0\n\
0 1 0 1 1 1\n4 0 1 2 3 0.5 0.5 0.5\n";
        let m = parse(s).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.positions[1], [1.0, 0.0, 0.0]);
    }

    #[test]
    fn huge_counts_fail_fast() {
        let e = parse(b"OFF\n4000000000 1 0\n0 0 0\n").unwrap_err();
        assert_eq!(e.at, Location::Line(2));
        assert!(e.message.contains("more than the"), "{}", e.message);
    }
}
