//! STL, ascii and binary, told apart by content.
//!
//! A binary STL is an 80-byte header, a little-endian `u32` triangle count `n`, then `n`
//! records of 50 bytes (normal, three corners as `f32`, a 2-byte attribute). Many binary files
//! begin with the word `solid`, so the size rule `84 + 50 n == len` decides before the header
//! word does. The declared count is checked against the size before anything is allocated.
//!
//! Our own parsing rather than stl_io's: stl_io reports neither the line of an ascii error nor
//! the byte offset of a binary one, parses ascii coordinates as `f32` and allocates a `String`
//! per token. The tests compare both readers on the same files.
//!
//! Triangles carry their own corners, so the soup is welded by exact coordinate equality,
//! vertices numbered in order of first appearance (report-v1): the rule of
//! [`crate::mesh::weld::weld_exact`], applied here while reading (no intermediate soup) with a
//! cheap hash instead of SipHash, which took most of the time on a million triangles. A test
//! checks that both give the same mesh.

use super::ParseError;
use super::text::FastHasher;
use super::text::{self, Lines};
use crate::mesh::Mesh;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};

/// Bytes before the first binary record: header and count.
const HEAD: usize = 84;
/// Bytes of one binary record.
const RECORD: usize = 50;

/// The bits of a position, with `-0.0` turned into `+0.0` so the two zeros weld.
#[derive(PartialEq, Eq, Clone, Copy)]
struct Key([u64; 3]);

impl Hash for Key {
    fn hash<H: Hasher>(&self, h: &mut H) {
        for &x in &self.0 {
            h.write_u64(x);
        }
    }
}

/// Builds the welded mesh corner by corner.
struct Welder {
    index: HashMap<Key, u32, BuildHasherDefault<FastHasher>>,
    mesh: Mesh,
}

impl Welder {
    fn with_capacity(triangles: usize) -> Self {
        let mut mesh = Mesh::default();
        mesh.triangles.reserve(triangles);
        mesh.positions.reserve(triangles / 2 + 3);
        Self {
            index: HashMap::with_capacity_and_hasher(triangles / 2 + 3, Default::default()),
            mesh,
        }
    }

    fn vertex(&mut self, p: [f64; 3]) -> u32 {
        let key = Key([
            (p[0] + 0.0).to_bits(),
            (p[1] + 0.0).to_bits(),
            (p[2] + 0.0).to_bits(),
        ]);
        let positions = &mut self.mesh.positions;
        *self.index.entry(key).or_insert_with(|| {
            positions.push(p);
            (positions.len() - 1) as u32
        })
    }

    fn triangle(&mut self, t: [[f64; 3]; 3]) {
        let t = [self.vertex(t[0]), self.vertex(t[1]), self.vertex(t[2])];
        self.mesh.triangles.push(t);
    }
}

/// Whether `bytes` is a binary STL by the size rule.
pub(crate) fn is_binary_by_size(bytes: &[u8]) -> bool {
    bytes.len() >= HEAD
        && HEAD as u64 + RECORD as u64 * declared(bytes) as u64 == bytes.len() as u64
}

/// Whether `bytes` looks like an ascii STL: first word `solid` and a `facet` or `endsolid`
/// soon after, with no NUL byte (binary headers are often padded with NULs).
pub(crate) fn looks_ascii(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(4096)];
    let trimmed = trim_start(head);
    if !starts_with_word(trimmed, b"solid") || head.contains(&0) {
        return false;
    }
    contains(head, b"facet") || contains(head, b"endsolid")
}

fn trim_start(b: &[u8]) -> &[u8] {
    let i = b
        .iter()
        .position(|c| !c.is_ascii_whitespace())
        .unwrap_or(b.len());
    &b[i..]
}

fn starts_with_word(b: &[u8], word: &[u8]) -> bool {
    b.len() >= word.len()
        && b[..word.len()].eq_ignore_ascii_case(word)
        && b.get(word.len()).is_none_or(|c| c.is_ascii_whitespace())
}

fn contains(hay: &[u8], needle: &[u8]) -> bool {
    hay.windows(needle.len())
        .any(|w| w.eq_ignore_ascii_case(needle))
}

fn declared(bytes: &[u8]) -> u32 {
    u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]])
}

/// Parses an STL file of either kind.
pub fn parse(bytes: &[u8]) -> Result<Mesh, ParseError> {
    if !is_binary_by_size(bytes)
        && starts_with_word(trim_start(bytes), b"solid")
        && !bytes[..bytes.len().min(4096)].contains(&0)
    {
        parse_ascii(bytes)
    } else {
        parse_binary(bytes)
    }
}

/// Parses a binary STL; errors carry byte offsets.
pub fn parse_binary(bytes: &[u8]) -> Result<Mesh, ParseError> {
    if bytes.len() < HEAD {
        return Err(ParseError::byte(
            bytes.len() as u64,
            format!(
                "binary STL too short: {} bytes, but the header and triangle count take {HEAD}",
                bytes.len()
            ),
        ));
    }
    let n = declared(bytes) as u64;
    let need = HEAD as u64 + RECORD as u64 * n;
    let have = bytes.len() as u64;
    if have < need {
        return Err(ParseError::byte(
            80,
            format!(
                "binary STL declares {n} triangles but holds only {have} bytes ({need} needed)"
            ),
        ));
    }
    if have > need {
        return Err(ParseError::byte(
            need,
            format!(
                "binary STL declares {n} triangles ({need} bytes) but holds {have} bytes: \
                 wrong triangle count or trailing data"
            ),
        ));
    }
    // The size check above bounds n by the bytes present, so this allocation is safe.
    let mut weld = Welder::with_capacity(n as usize);
    for (i, rec) in bytes[HEAD..].chunks_exact(RECORD).enumerate() {
        let f = |k: usize| {
            let o = 12 + 4 * k;
            f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]) as f64
        };
        let tri = [[f(0), f(1), f(2)], [f(3), f(4), f(5)], [f(6), f(7), f(8)]];
        if let Some(k) = (0..9).find(|&k| !tri[k / 3][k % 3].is_finite()) {
            let offset = (HEAD + i * RECORD + 12 + 4 * k) as u64;
            return Err(ParseError::byte(
                offset,
                format!(
                    "triangle {i} has a non-finite coordinate {}",
                    tri[k / 3][k % 3]
                ),
            ));
        }
        weld.triangle(tri);
    }
    Ok(weld.mesh)
}

/// Where the ascii parser is inside a facet.
#[derive(Clone, Copy, PartialEq, Eq)]
enum State {
    /// Between facets (or before the first).
    Outside,
    /// After `facet normal ...`, expecting `outer loop`.
    Facet,
    /// Inside `outer loop`, collecting `vertex` lines.
    Loop,
    /// After `endloop`, expecting `endfacet`.
    EndLoop,
}

/// Parses an ascii STL; errors carry 1-based lines. Several `solid` blocks in one file are
/// read one after the other; loops of more than three vertices are fanned.
pub fn parse_ascii(bytes: &[u8]) -> Result<Mesh, ParseError> {
    let mut weld = Welder::with_capacity(text::capped(u64::MAX, bytes.len(), 250));
    let mut corners: Vec<[f64; 3]> = Vec::with_capacity(4);
    let mut state = State::Outside;
    let mut in_solid = false;
    let mut loop_line = 0;
    let mut lines = Lines::new(bytes);
    for (no, raw) in &mut lines {
        // A solid's name is free text (often in a legacy encoding): only its keyword is read.
        let trimmed = trim_start(raw);
        let line = if starts_with_word(trimmed, b"solid") {
            "solid"
        } else if starts_with_word(trimmed, b"endsolid") {
            "endsolid"
        } else {
            text::utf8(no, raw)?
        };
        let mut tok = text::tokens(line);
        let Some(word) = tok.next() else { continue };
        let unexpected = |what: &str| {
            Err(ParseError::line(
                no,
                format!("expected {what}, found '{}'", text::clip(word)),
            ))
        };
        match (state, word) {
            (State::Outside, "solid") if !in_solid => in_solid = true,
            (State::Outside, "endsolid") if in_solid => in_solid = false,
            (State::Outside, "facet") if in_solid => {
                match tok.next() {
                    Some("normal") => {}
                    _ => return Err(ParseError::line(no, "expected 'facet normal nx ny nz'")),
                }
                state = State::Facet;
            }
            (State::Outside, _) if in_solid => return unexpected("'facet' or 'endsolid'"),
            (State::Outside, _) => return unexpected("'solid'"),
            (State::Facet, "outer") => {
                if tok.next() != Some("loop") {
                    return Err(ParseError::line(no, "expected 'outer loop'"));
                }
                state = State::Loop;
                loop_line = no;
                corners.clear();
            }
            (State::Facet, _) => return unexpected("'outer loop'"),
            (State::Loop, "vertex") => {
                let x = text::coordinate(no, tok.next(), "x coordinate")?;
                let y = text::coordinate(no, tok.next(), "y coordinate")?;
                let z = text::coordinate(no, tok.next(), "z coordinate")?;
                if let Some(extra) = tok.next() {
                    return Err(ParseError::line(
                        no,
                        format!(
                            "unexpected '{}' after the vertex coordinates",
                            text::clip(extra)
                        ),
                    ));
                }
                corners.push([x, y, z]);
            }
            (State::Loop, "endloop") => {
                if corners.len() < 3 {
                    return Err(ParseError::line(
                        loop_line,
                        format!(
                            "facet loop has {} vertices, a triangle needs 3",
                            corners.len()
                        ),
                    ));
                }
                for k in 1..corners.len() - 1 {
                    weld.triangle([corners[0], corners[k], corners[k + 1]]);
                }
                state = State::EndLoop;
            }
            (State::Loop, _) => return unexpected("'vertex' or 'endloop'"),
            (State::EndLoop, "endfacet") => state = State::Outside,
            (State::EndLoop, _) => return unexpected("'endfacet'"),
        }
    }
    if state != State::Outside {
        return Err(ParseError::line(
            lines.last_line(),
            "file ends inside a facet",
        ));
    }
    Ok(weld.mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::Location;

    fn binary(tris: &[[[f32; 3]; 3]], header: &[u8]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b[..header.len()].copy_from_slice(header);
        b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend_from_slice(&[0u8; 12]);
            for p in t {
                for c in p {
                    b.extend_from_slice(&c.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0, 0]);
        }
        b
    }

    const SQUARE: [[[f32; 3]; 3]; 2] = [
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
        [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ];

    #[test]
    fn binary_starting_with_solid_is_read_as_binary() {
        let b = binary(&SQUARE, b"solid but binary");
        let m = parse(&b).unwrap();
        assert_eq!(m.n_vertices(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn weld_while_reading_equals_weld_exact() {
        // A soup with many shared corners, signed zeros and f32-widened coordinates.
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (((seed >> 33) % 7) as f32 * 0.5 - 1.5, (seed >> 40) & 1 == 1)
        };
        let mut tris = Vec::new();
        for _ in 0..2000 {
            let mut t = [[0f32; 3]; 3];
            for p in &mut t {
                for c in p.iter_mut() {
                    let (v, odd) = next();
                    *c = if v == 0.0 && odd { -0.0 } else { v };
                }
            }
            tris.push(t);
        }
        let soup: Vec<[[f64; 3]; 3]> = tris
            .iter()
            .map(|t| t.map(|p| p.map(|c| c as f64)))
            .collect();
        let ours = parse(&binary(&tris, b"")).unwrap();
        assert_eq!(ours, crate::mesh::weld::weld_exact(&soup));
        assert!(ours.n_vertices() < 400);
    }

    #[test]
    fn huge_declared_count_fails_before_allocating() {
        let mut b = binary(&[], b"");
        b[80..84].copy_from_slice(&4_000_000_000u32.to_le_bytes());
        let e = parse(&b).unwrap_err();
        assert_eq!(e.at, Location::Byte(80));
        assert!(
            e.message
                .contains("declares 4000000000 triangles but holds only 84 bytes")
        );
    }

    #[test]
    fn ascii_fans_loops_and_names_lines() {
        let s = b"solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
vertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid q\n";
        let m = parse(s).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        let bad = b"solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 x\n";
        let e = parse(bad).unwrap_err();
        assert_eq!(e.at, Location::Line(4));
        // The same file with classic Mac OS line ends (a lone CR): the same mesh, and errors
        // still name the line.
        let cr: Vec<u8> = s
            .iter()
            .map(|&b| if b == b'\n' { b'\r' } else { b })
            .collect();
        assert_eq!(parse(&cr).unwrap(), m);
        let bad_cr: Vec<u8> = bad
            .iter()
            .map(|&b| if b == b'\n' { b'\r' } else { b })
            .collect();
        assert_eq!(parse(&bad_cr).unwrap_err().at, Location::Line(4));
    }
}
