//! Object File Format: a header keyword (`OFF`, or a variant with per-vertex colours `C`,
//! normals `N` or texture coordinates `ST`, such as `COFF`, `NOFF`, `CNOFF`, `STOFF`), the
//! counts `vertices faces edges`, the vertices as `x y z [normal] [colour] [texture]`, then
//! the faces as `k i1 .. ik [colour]`. `#` starts a comment. Polygons are fanned from their
//! first corner.
//!
//! OFF is free-format: it is read as tokens, not lines. The keyword may be glued to the counts
//! (`OFF8 6 12`) or left out (the file then starts with the counts; such a file is told by its
//! `.off` extension). A record may span lines, and several vertices may share a line: after a
//! vertex's `z`, the values its variant declares (3 of a normal, 4 of a colour, 2 of texture
//! coordinates; fewer at the end of the line, a colour of 3) are taken from the same line, and
//! what follows on it is the next vertex. After a face's last index, the rest of the line is
//! more faces when it reads as whole face records (a count of at least 3, then as many indices
//! in range), and the face's colour (ignored) otherwise, as Geomview's colour runs to the end
//! of the line. Four-dimensional (`4OFF`, `nOFF`) and binary OFF (`OFF BINARY`) are refused.

use super::ParseError;
use super::text::{self, Lines};
use crate::mesh::Mesh;

/// The prefix of a header keyword (`C`, `N`, `ST`, ...) as flags, if we read it.
#[derive(Clone, Copy, Default)]
struct Variant {
    normals: bool,
    colours: bool,
    texture: bool,
}

impl Variant {
    fn parse(prefix: &str) -> Option<Self> {
        let texture = prefix.starts_with("ST");
        let rest = prefix.strip_prefix("ST").unwrap_or(prefix);
        let colours = rest.starts_with('C');
        let rest = rest.strip_prefix('C').unwrap_or(rest);
        let normals = rest.starts_with('N');
        let rest = rest.strip_prefix('N').unwrap_or(rest);
        rest.is_empty().then_some(Self {
            normals,
            colours,
            texture,
        })
    }

    /// Values that follow a vertex's `x y z`.
    fn extra(self) -> usize {
        3 * self.normals as usize + 4 * self.colours as usize + 2 * self.texture as usize
    }
}

/// Splits a first token into its keyword's prefix (before `OFF`) and what is glued after it.
fn split_keyword(word: &str) -> Option<(&str, &str)> {
    let i = word.find("OFF")?;
    Some((&word[..i], &word[i + 3..]))
}

/// Whether `word` is an OFF header keyword we read, alone or glued to the vertex count
/// (`OFF8`).
pub(crate) fn is_header(word: &str) -> bool {
    split_keyword(word).is_some_and(|(prefix, glued)| {
        Variant::parse(prefix).is_some() && glued.bytes().next().is_none_or(|b| b.is_ascii_digit())
    })
}

/// The tokens of an OFF file, each with its line, comments removed.
struct Tokens<'a> {
    lines: Lines<'a>,
    /// The current line's tokens, and how many of them were taken.
    line: Vec<&'a str>,
    taken: usize,
    /// The current line's number.
    no: usize,
}

impl<'a> Tokens<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Self {
            lines: Lines::new(bytes),
            line: Vec::new(),
            taken: 0,
            no: 0,
        }
    }

    /// The next token, on this line or a later one.
    fn next(&mut self) -> Result<Option<(usize, &'a str)>, ParseError> {
        while self.taken == self.line.len() {
            let Some((no, raw)) = self.lines.next() else {
                return Ok(None);
            };
            let line = text::utf8(no, text::strip_comment(raw, b'#'))?;
            self.line.clear();
            self.line.extend(text::tokens(line));
            self.taken = 0;
            self.no = no;
        }
        self.taken += 1;
        Ok(Some((self.no, self.line[self.taken - 1])))
    }

    /// The tokens left on the current line.
    fn rest_of_line(&self) -> &[&'a str] {
        &self.line[self.taken..]
    }

    /// Drops the tokens left on the current line.
    fn skip_line(&mut self) {
        self.taken = self.line.len();
    }

    /// The number of the last line read.
    fn last_line(&self) -> usize {
        self.lines.last_line()
    }
}

/// Whether `rest` reads as whole face records over vertices `0..nv`.
fn whole_faces(rest: &[&str], nv: u64) -> bool {
    let mut at = 0;
    while at < rest.len() {
        let Ok(k) = rest[at].parse::<u64>() else {
            return false;
        };
        if k < 3 || (rest.len() - at - 1) < k as usize {
            return false;
        }
        let indices = &rest[at + 1..at + 1 + k as usize];
        if !indices
            .iter()
            .all(|t| t.parse::<u64>().is_ok_and(|i| i < nv))
        {
            return false;
        }
        at += 1 + k as usize;
    }
    !rest.is_empty()
}

/// Parses an OFF file.
pub fn parse(bytes: &[u8]) -> Result<Mesh, ParseError> {
    let bytes = text::decode(bytes)?;
    let bytes: &[u8] = &bytes;
    let mut tok = Tokens::new(bytes);
    let Some((no, first)) = tok.next()? else {
        return Err(ParseError::whole("empty file"));
    };
    // The vertex count when it is the first token (no keyword) or glued to the keyword.
    let mut glued: Option<(usize, &str)> = None;
    let variant = if first.bytes().all(|b| b.is_ascii_digit()) {
        glued = Some((no, first));
        Variant::default()
    } else {
        let Some((prefix, rest)) = split_keyword(first) else {
            return Err(ParseError::line(
                no,
                format!(
                    "not an OFF file: expected 'OFF' or the counts, found '{}'",
                    text::clip(first)
                ),
            ));
        };
        let Some(variant) = Variant::parse(prefix) else {
            return Err(ParseError::line(
                no,
                format!(
                    "'{}' (four-dimensional or unknown OFF variant) is not supported",
                    text::clip(first)
                ),
            ));
        };
        if !rest.is_empty() {
            glued = Some((no, rest));
        } else if tok.rest_of_line().first() == Some(&"BINARY") {
            return Err(ParseError::line(
                no,
                "binary OFF is not supported: write it as text OFF (or PLY, STL)",
            ));
        }
        variant
    };
    let mut count = |what: &str| -> Result<(usize, u64), ParseError> {
        let t = match glued.take() {
            Some(t) => Some(t),
            None => tok.next()?,
        };
        let line = t.map_or(tok.last_line(), |t| t.0);
        if t.is_none() {
            return Err(ParseError::line(
                line,
                "the file ends before the vertex and face counts",
            ));
        }
        Ok((line, text::count(line, t.map(|t| t.1), what)?))
    };
    let (_, nv) = count("vertex count")?;
    let (counts_line, nf) = count("face count")?;
    // The edge count, never used, is taken when it is on the face count's line.
    if !tok.rest_of_line().is_empty() {
        tok.next()?;
    }
    if nv > u32::MAX as u64 {
        return Err(ParseError::line(
            counts_line,
            format!("{nv} vertices is more than this tool addresses (2^32 - 1)"),
        ));
    }
    // A vertex takes at least 6 bytes ("0 0 0\n"), a face 8 ("3 0 1 2\n").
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
    let what = ["x coordinate", "y coordinate", "z coordinate"];
    for done in 0..nv {
        let mut p = [0.0; 3];
        for k in 0..3 {
            let t = tok.next()?;
            if t.is_none() && k == 0 {
                return Err(ParseError::line(
                    tok.last_line(),
                    format!("the file ends after {done} of the {nv} vertices"),
                ));
            }
            let line = t.map_or(tok.last_line(), |t| t.0);
            p[k] = text::coordinate(line, t.map(|t| t.1), what[k])?;
        }
        // The variant's values after z, from z's line.
        let extra = variant.extra().min(tok.rest_of_line().len());
        for _ in 0..extra {
            tok.next()?;
        }
        mesh.positions.push(p);
    }
    let mut poly: Vec<u32> = Vec::with_capacity(8);
    // The line whose remaining tokens were found to be whole faces.
    let mut faces_line = 0;
    for done in 0..nf {
        let Some((no, t)) = tok.next()? else {
            return Err(ParseError::line(
                tok.last_line(),
                format!("the file ends after {done} of the {nf} faces"),
            ));
        };
        let k = text::count(no, Some(t), "number of face vertices")?;
        if k < 3 {
            return Err(ParseError::line(
                no,
                format!("a face needs at least 3 vertices, this one has {k}"),
            ));
        }
        poly.clear();
        for listed in 0..k {
            let Some((no, t)) = tok.next()? else {
                return Err(ParseError::line(
                    tok.last_line(),
                    format!(
                        "the file ends inside face {} of {nf}: it declares {k} vertices and \
                         lists {listed}",
                        done + 1
                    ),
                ));
            };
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
        // The rest of the line: more faces, or this face's colour.
        if tok.no != faces_line {
            if whole_faces(tok.rest_of_line(), nv) {
                faces_line = tok.no;
            } else {
                tok.skip_line();
            }
        }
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
        assert!(is_header("OFF8") && !is_header("OFFx") && !is_header("8"));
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

    #[test]
    fn tokens_not_lines() {
        // Glued keyword, two vertices a line, a vertex over two lines, a face over two lines
        // with its colour, two faces on one line.
        let s = b"OFF4 3 0\n0 0 0  1 0 0\n1 1 # comment\n 0\n0 1 0\n3 0 1\n 2 255 0 0\n\
3 0 2 3 3 1 3 2\n";
        let m = parse(s).unwrap();
        assert_eq!(m.positions[2], [1.0, 1.0, 0.0]);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [1, 3, 2]]);
        // Without the keyword, and with a colour that is not whole faces.
        let m = parse(b"4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 1 2 3\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        let e = parse(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n").unwrap_err();
        assert_eq!(e.at, Location::Line(6));
        assert!(
            e.message.contains("ends inside face 1 of 1"),
            "{}",
            e.message
        );
    }
}
