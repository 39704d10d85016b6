//! Wavefront OBJ: `v` and `f` statements; polygons fanned from their first corner.
//!
//! Face corners may be `v`, `v/vt`, `v/vt/vn` or `v//vn`; only `v` is used. Indices are
//! 1-based, negative ones count back from the last vertex defined so far. Texture coordinates,
//! normals, groups, objects, smoothing, materials, lines and points are ignored.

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

/// Parses an OBJ file.
pub fn parse(bytes: &[u8]) -> Result<Mesh, ParseError> {
    let mut mesh = Mesh::default();
    mesh.positions
        .reserve(text::capped(u64::MAX, bytes.len(), 64));
    mesh.triangles
        .reserve(text::capped(u64::MAX, bytes.len(), 64));
    let mut poly: Vec<u32> = Vec::with_capacity(8);
    // The largest forward reference (a positive index past the vertices read so far) and its
    // line: legal OBJ as long as the vertex is defined later, checked at the end.
    let mut forward: Option<(u64, usize)> = None;
    for (no, raw) in Lines::new(bytes) {
        let raw = text::strip_comment(raw, b'#');
        let line = text::utf8(no, raw)?;
        let mut tok = text::tokens(line);
        let Some(word) = tok.next() else { continue };
        match word {
            "v" => {
                let x = text::coordinate(no, tok.next(), "x coordinate")?;
                let y = text::coordinate(no, tok.next(), "y coordinate")?;
                let z = text::coordinate(no, tok.next(), "z coordinate")?;
                if mesh.positions.len() >= u32::MAX as usize {
                    return Err(ParseError::line(
                        no,
                        "more vertices than this tool addresses (2^32 - 1)",
                    ));
                }
                mesh.positions.push([x, y, z]);
            }
            "f" | "fo" => {
                poly.clear();
                let n = mesh.positions.len() as i64;
                for corner in tok {
                    let v = corner.split('/').next().unwrap_or("");
                    let i: i64 = v.parse().map_err(|_| {
                        ParseError::line(
                            no,
                            format!(
                                "face corner '{}' does not start with a vertex index",
                                text::clip(corner)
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
            w if ignored(w) => {}
            w => {
                return Err(ParseError::line(
                    no,
                    format!("unknown OBJ statement '{}'", text::clip(w)),
                ));
            }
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
        let m = parse(s).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn forward_reference_out_of_range_names_its_line() {
        let s = b"v 0 0 0\nf 1 2 3\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
        let e = parse(s).unwrap_err();
        assert_eq!(e.at, Location::Line(5));
        assert!(e.message.contains("index 4 is out of range"));
        assert!(parse(&s[..s.len() - 8]).is_ok());
    }
}
