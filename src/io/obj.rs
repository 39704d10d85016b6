//! Wavefront OBJ: `v` and `f` statements; polygons fanned from their first corner.
//!
//! Face corners may be `v`, `v/vt`, `v/vt/vn` or `v//vn`; only `v` is used. Indices are
//! 1-based, negative ones count back from the last vertex defined so far. Texture coordinates,
//! normals, groups, objects, smoothing, materials, lines, points and the free-form statements
//! of the specification are ignored; any other statement (`t` crease tags, `vw` weights, an
//! exporter's own keywords) is skipped and counted in one warning, so long as its keyword does
//! not start like a number (a vertex line that lost its `v` would renumber every later face).
//!
//! A line ending with `\` continues on the next (the backslash and the line break read as a
//! space); errors name the line of the token at fault. Names (`usemtl`, `g`, `o`, `mtllib`)
//! may hold any bytes: only numbers must be UTF-8. Text written as UTF-16 with a byte-order
//! mark is decoded first.

use super::ParseError;
use super::text::{self, Lines};
use crate::mesh::Mesh;

/// Whether `word` is an OBJ statement we skip (its data does not change the surface).
fn ignored(word: &str) -> bool {
    matches!(
        word,
        "vt" | "vn"
            | "vp"
            | "g"
            | "o"
            | "s"
            | "usemtl"
            | "mtllib"
            | "l"
            | "p"
            | "mg"
            | "lod"
            | "maplib"
            | "usemap"
            | "shadow_obj"
            | "trace_obj"
            | "bevel"
            | "c_interp"
            | "d_interp"
            | "cstype"
            | "deg"
            | "bmat"
            | "step"
            | "curv"
            | "curv2"
            | "surf"
            | "parm"
            | "trim"
            | "hole"
            | "scrv"
            | "sp"
            | "end"
            | "con"
            | "call"
            | "csh"
            | "ctech"
            | "stech"
    )
}

/// A token as text, or an error naming `line` when it is not UTF-8 (`what` names it).
fn token<'a>(line: usize, t: &'a [u8], what: &str) -> Result<&'a str, ParseError> {
    std::str::from_utf8(t).map_err(|e| {
        ParseError::line(
            line,
            format!(
                "the {what} is not valid UTF-8 text (byte 0x{:02X})",
                t[e.valid_up_to()]
            ),
        )
    })
}

/// Reads the next statement into `toks` (each token with its line), joining lines that end
/// with a backslash; false at the end of the file.
fn statement<'a>(lines: &mut Lines<'a>, toks: &mut Vec<(usize, &'a [u8])>) -> bool {
    toks.clear();
    let mut any = false;
    for (no, raw) in lines.by_ref() {
        any = true;
        let body = text::strip_comment(raw, b'#').trim_ascii_end();
        let (body, continued) = match body {
            [head @ .., b'\\'] => (head, true),
            _ => (body, false),
        };
        toks.extend(
            body.split(|b| b.is_ascii_whitespace())
                .filter(|t| !t.is_empty())
                .map(|t| (no, t)),
        );
        if !continued {
            return true;
        }
    }
    // A backslash on the last line continues onto nothing: the statement ends there.
    any
}

/// Parses an OBJ file; statements skipped go to `warnings` (one line for all).
pub fn parse(bytes: &[u8], warnings: &mut Vec<String>) -> Result<Mesh, ParseError> {
    let bytes = text::decode(bytes)?;
    let bytes: &[u8] = &bytes;
    let mut mesh = Mesh::default();
    mesh.positions
        .reserve(text::capped(u64::MAX, bytes.len(), 64));
    mesh.triangles
        .reserve(text::capped(u64::MAX, bytes.len(), 64));
    let mut poly: Vec<u32> = Vec::with_capacity(8);
    let mut toks: Vec<(usize, &[u8])> = Vec::with_capacity(16);
    let mut skipped = text::Skipped::default();
    // The largest forward reference (a positive index past the vertices read so far) and its
    // line: legal OBJ as long as the vertex is defined later, checked at the end.
    let mut forward: Option<(u64, usize)> = None;
    let mut lines = Lines::new(bytes);
    while statement(&mut lines, &mut toks) {
        let Some(&(no, word)) = toks.first() else {
            continue;
        };
        match word {
            b"v" => {
                let what = ["x coordinate", "y coordinate", "z coordinate"];
                let mut p = [0.0; 3];
                for k in 0..3 {
                    let (line, t) = match toks.get(1 + k) {
                        Some(&(line, t)) => (line, Some(token(line, t, what[k])?)),
                        None => (toks[toks.len() - 1].0, None),
                    };
                    p[k] = text::coordinate(line, t, what[k])?;
                }
                if mesh.positions.len() >= u32::MAX as usize {
                    return Err(ParseError::line(
                        no,
                        "more vertices than this tool addresses (2^32 - 1)",
                    ));
                }
                mesh.positions.push(p);
            }
            b"f" | b"fo" => {
                poly.clear();
                let n = mesh.positions.len() as i64;
                for &(no, corner) in &toks[1..] {
                    let v = corner.split(|&b| b == b'/').next().unwrap_or(b"");
                    let i: i64 = std::str::from_utf8(v)
                        .ok()
                        .and_then(|v| v.parse().ok())
                        .ok_or_else(|| {
                            ParseError::line(
                                no,
                                format!(
                                    "face corner '{}' does not start with a vertex index",
                                    text::clip(&String::from_utf8_lossy(corner))
                                ),
                            )
                        })?;
                    let index = if i > 0 {
                        if i > n {
                            let i = i as u64;
                            if forward.is_none_or(|(f, _)| i > f) {
                                forward = Some((i, no));
                            }
                        }
                        if i > u32::MAX as i64 {
                            return Err(ParseError::line(
                                no,
                                format!("vertex index {i} is out of range"),
                            ));
                        }
                        (i - 1) as u32
                    } else if i < 0 {
                        if -i > n {
                            return Err(ParseError::line(
                                no,
                                format!(
                                    "relative vertex index {i} reaches before the first vertex \
                                     ({n} defined so far)"
                                ),
                            ));
                        }
                        (n + i) as u32
                    } else {
                        return Err(ParseError::line(
                            no,
                            "vertex index 0 is invalid (OBJ indices start at 1)",
                        ));
                    };
                    poly.push(index);
                }
                if poly.len() < 3 {
                    return Err(ParseError::line(
                        no,
                        format!(
                            "a face needs at least 3 vertices, this one has {}",
                            poly.len()
                        ),
                    ));
                }
                for k in 1..poly.len() - 1 {
                    mesh.triangles.push([poly[0], poly[k], poly[k + 1]]);
                }
            }
            w if std::str::from_utf8(w).is_ok_and(ignored) => {}
            [b'0'..=b'9' | b'+' | b'-' | b'.', ..] => {
                return Err(ParseError::line(
                    no,
                    format!(
                        "a statement starts with '{}', a number: is its keyword ('v') missing?",
                        text::clip(&String::from_utf8_lossy(word))
                    ),
                ));
            }
            w => skipped.add(w, no),
        }
    }
    if let Some((i, no)) = forward {
        if i > mesh.positions.len() as u64 {
            return Err(ParseError::line(
                no,
                format!(
                    "vertex index {i} is out of range (the file defines {} vertices)",
                    mesh.positions.len()
                ),
            ));
        }
    }
    warnings.extend(skipped.warning("OBJ statements this reader does not use"));
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::Location;

    #[test]
    fn slashes_negative_indices_and_fans() {
        let s = b"# square\nmtllib a.mtl\no sq\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\n\
vn 0 0 1\ns off\nusemtl m\nf 1/1/1 2//1 -2/1 -1\n";
        let m = parse(s, &mut Vec::new()).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn forward_reference_out_of_range_names_its_line() {
        let s = b"v 0 0 0\nf 1 2 3\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
        let e = parse(s, &mut Vec::new()).unwrap_err();
        assert_eq!(e.at, Location::Line(5));
        assert!(e.message.contains("index 4 is out of range"));
        assert!(parse(&s[..s.len() - 8], &mut Vec::new()).is_ok());
    }

    #[test]
    fn continuation_unknown_statements_and_latin1_names() {
        let s = b"v 0 0 0\nv 1 0 \\\n 0\nv 0 1 0 # not continued \\\nusemtl m\xe9tal\nt crease 2/1 1 2 3.0\n\
vw 1 0.5\nt crease 2/1 2 3 1.0\nf 1 \\\n2 \\\n 3\n";
        let mut w = Vec::new();
        let m = parse(s, &mut w).unwrap();
        assert_eq!(
            m.positions,
            vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        );
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(
            w,
            vec![
                "skipped 3 OBJ statements this reader does not use: 't' x2 (first at line 6), \
                 'vw' x1 (first at line 7)"
                    .to_string()
            ]
        );
        // The error names the line of the token at fault, not the statement's first.
        let e = parse(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n  3 q\n", &mut w).unwrap_err();
        assert_eq!(e.at, Location::Line(5));
        let e = parse(b"v 0 0 0\n1 0 0\n", &mut w).unwrap_err();
        assert_eq!(e.at, Location::Line(2));
    }

    #[test]
    fn utf16_with_a_byte_order_mark() {
        let text = "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\ng caf\u{e9}\r\nf 1 2 3\r\n";
        let mut le = vec![0xFF, 0xFE];
        let mut be = vec![0xFE, 0xFF];
        for u in text.encode_utf16() {
            le.extend_from_slice(&u.to_le_bytes());
            be.extend_from_slice(&u.to_be_bytes());
        }
        let plain = parse(text.as_bytes(), &mut Vec::new()).unwrap();
        assert_eq!(parse(&le, &mut Vec::new()).unwrap(), plain);
        assert_eq!(parse(&be, &mut Vec::new()).unwrap(), plain);
        le.pop();
        assert!(matches!(
            parse(&le, &mut Vec::new()).unwrap_err().at,
            Location::Byte(_)
        ));
    }
}
