//! PLY, ascii and binary (little and big endian).
//!
//! The header is parsed here rather than by ply-rs: ply-rs reports neither the byte offset of a
//! binary error nor the line of a bad value, and builds a map per element, which is slow on
//! large meshes. The tests compare both readers on the same files.
//!
//! What is read: `x`, `y`, `z` of element `vertex` (any numeric type) and the list
//! `vertex_indices` (or `vertex_index`) of element `face` (any integer types), polygons fanned
//! from their first corner, and of element `tristrips` (triangle strips, as written by rply
//! and Turk's tools: `-1` restarts a strip, every other triangle's winding flipped, triangles
//! with a repeated corner, which join strips, dropped). Every other element and property is
//! skipped by its declared type. Declared counts are checked against the bytes present before
//! anything is allocated. A header line that starts with no PLY keyword (`Created by ...`
//! written without `comment`) is skipped, with a warning.

use super::ParseError;
use super::text::{self, Lines};
use crate::mesh::Mesh;

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Self::F32 | Self::F64)
    }
}

/// A property's type: one scalar, or a list with its count type and item type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

impl Kind {
    /// Fewest bytes the property takes in a binary body.
    fn min_size(self) -> usize {
        match self {
            Kind::Scalar(s) => s.size(),
            Kind::List { count, .. } => count.size(),
        }
    }
}

/// What a property means to us.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    X,
    Y,
    Z,
    Indices,
    Skip,
}

#[derive(Debug)]
struct Element<'a> {
    name: &'a str,
    count: u64,
    props: Vec<(Kind, Role)>,
    line: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

struct Header<'a> {
    encoding: Encoding,
    elements: Vec<Element<'a>>,
    /// Byte offset of the body.
    body: usize,
    /// Number of the body's first line (ascii).
    body_line: usize,
    /// Declared number of vertices.
    n_vertices: u64,
}

/// Whether element `e` holds polygons (`face`) or triangle strips (`tristrips`).
fn shape(e: &Element) -> Option<Shape> {
    match e.name {
        "face" => Some(Shape::Polygons),
        "tristrips" => Some(Shape::Strips),
        _ => None,
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    Polygons,
    Strips,
}

fn header<'a>(bytes: &'a [u8], warnings: &mut Vec<String>) -> Result<Header<'a>, ParseError> {
    let mut pos = 0;
    let mut no = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    // Element names seen so far (a set, so a header of a million elements stays linear).
    let mut names = std::collections::HashSet::new();
    let mut skipped = text::Skipped::default();
    // The first line skipped, named in the errors a misspelt keyword would cause.
    let mut first_skipped: Option<(usize, &str)> = None;
    loop {
        no += 1;
        if pos >= bytes.len() {
            return Err(ParseError::line(
                no - 1,
                "the header ends without 'end_header'",
            ));
        }
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| pos + i);
        let mut raw = &bytes[pos..end];
        pos = (end + 1).min(bytes.len());
        if let [head @ .., b'\r'] = raw {
            raw = head;
        }
        let line = text::utf8(no, raw)?;
        let mut tok = text::tokens(line);
        let word = tok.next();
        if no == 1 {
            if word != Some("ply") || tok.next().is_some() {
                return Err(ParseError::line(
                    1,
                    "not a PLY file: the first line must be 'ply'",
                ));
            }
            continue;
        }
        match word {
            None => continue,
            Some("comment" | "obj_info") => continue,
            Some("format") => {
                if encoding.is_some() {
                    return Err(ParseError::line(no, "a second 'format' line"));
                }
                encoding = Some(match tok.next() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Little,
                    Some("binary_big_endian") => Encoding::Big,
                    other => {
                        return Err(ParseError::line(
                            no,
                            format!(
                                "unknown PLY format '{}' (expected ascii, binary_little_endian \
                                 or binary_big_endian)",
                                text::clip(other.unwrap_or(""))
                            ),
                        ));
                    }
                });
            }
            Some("element") => {
                let name = tok
                    .next()
                    .ok_or_else(|| ParseError::line(no, "element without a name"))?;
                let count = text::count(no, tok.next(), "element count")?;
                if !names.insert(name) {
                    return Err(ParseError::line(
                        no,
                        format!("element '{}' declared twice", text::clip(name)),
                    ));
                }
                elements.push(Element {
                    name,
                    count,
                    props: Vec::new(),
                    line: no,
                });
            }
            Some("property") => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| ParseError::line(no, "a property before any element"))?;
                let scalar = |t: Option<&str>| -> Result<Scalar, ParseError> {
                    let t = t.ok_or_else(|| ParseError::line(no, "property without a type"))?;
                    Scalar::parse(t).ok_or_else(|| {
                        ParseError::line(no, format!("unknown property type '{}'", text::clip(t)))
                    })
                };
                let first = tok.next();
                let kind = if first == Some("list") {
                    let count = scalar(tok.next())?;
                    let item = scalar(tok.next())?;
                    if !count.is_integer() {
                        return Err(ParseError::line(
                            no,
                            "a list count type must be an integer type",
                        ));
                    }
                    Kind::List { count, item }
                } else {
                    Kind::Scalar(scalar(first)?)
                };
                let name = tok
                    .next()
                    .ok_or_else(|| ParseError::line(no, "property without a name"))?;
                let role = match (element.name, name, kind) {
                    ("vertex", "x", Kind::Scalar(_)) => Role::X,
                    ("vertex", "y", Kind::Scalar(_)) => Role::Y,
                    ("vertex", "z", Kind::Scalar(_)) => Role::Z,
                    (
                        "face" | "tristrips",
                        "vertex_indices" | "vertex_index",
                        Kind::List { item, .. },
                    ) => {
                        if !item.is_integer() {
                            return Err(ParseError::line(
                                no,
                                "face indices must be of an integer type",
                            ));
                        }
                        Role::Indices
                    }
                    _ => Role::Skip,
                };
                if role != Role::Skip && element.props.iter().any(|p| p.1 == role) {
                    return Err(ParseError::line(
                        no,
                        format!("property '{name}' declared twice"),
                    ));
                }
                element.props.push((kind, role));
            }
            Some("end_header") => break,
            Some(other) => {
                skipped.add(other.as_bytes(), no);
                first_skipped.get_or_insert((no, other));
            }
        }
    }
    warnings.extend(skipped.warning("PLY header lines that start with no PLY keyword"));
    let hint = || match first_skipped {
        Some((line, word)) => format!(
            " (line {line}, starting '{}', was skipped as no PLY keyword)",
            text::clip(word)
        ),
        None => String::new(),
    };
    let encoding =
        encoding.ok_or_else(|| ParseError::line(no, "the header has no 'format' line"))?;
    let mut n_vertices = 0;
    for e in &elements {
        let has = |r: Role| e.props.iter().any(|p| p.1 == r);
        if e.name == "vertex" {
            if !(has(Role::X) && has(Role::Y) && has(Role::Z)) {
                return Err(ParseError::line(
                    e.line,
                    format!("element 'vertex' lacks property x, y or z{}", hint()),
                ));
            }
            n_vertices = e.count;
        }
        if shape(e).is_some() && !has(Role::Indices) && e.count > 0 {
            return Err(ParseError::line(
                e.line,
                format!(
                    "element '{}' has no list property 'vertex_indices'{}",
                    e.name,
                    hint()
                ),
            ));
        }
    }
    if n_vertices > u32::MAX as u64 {
        return Err(ParseError::line(
            elements
                .iter()
                .find(|e| e.name == "vertex")
                .map_or(no, |e| e.line),
            format!("{n_vertices} vertices is more than this tool addresses (2^32 - 1)"),
        ));
    }
    // Fail fast when the declared counts need more bytes than the body holds.
    let body_len = (bytes.len() - pos) as u128;
    let mut need: u128 = 0;
    for e in &elements {
        let per: usize = match encoding {
            Encoding::Ascii => 2 * e.props.len(),
            _ => e.props.iter().map(|p| p.0.min_size()).sum(),
        };
        need += e.count as u128 * per as u128;
        if need > body_len {
            let msg = format!(
                "the header declares {} '{}' elements of at least {per} bytes each, but the \
                 body holds only {body_len} bytes",
                e.count,
                text::clip(e.name)
            );
            return Err(match encoding {
                Encoding::Ascii => ParseError::line(e.line, msg),
                _ => ParseError::byte(pos as u64, msg),
            });
        }
    }
    Ok(Header {
        encoding,
        elements,
        body: pos,
        body_line: no + 1,
        n_vertices,
    })
}

/// Parses a PLY file; header lines skipped go to `warnings`.
pub fn parse(bytes: &[u8], warnings: &mut Vec<String>) -> Result<Mesh, ParseError> {
    let h = header(bytes, warnings)?;
    match h.encoding {
        Encoding::Ascii => ascii(bytes, &h),
        Encoding::Little => binary(bytes, &h, false),
        Encoding::Big => binary(bytes, &h, true),
    }
}

/// Reserves room for what an element declares, capped by what the bytes can hold.
fn reserve_for(mesh: &mut Mesh, e: &Element, available: usize) {
    if e.name == "vertex" {
        mesh.positions.reserve(text::capped(e.count, available, 3));
    } else if shape(e).is_some() {
        mesh.triangles.reserve(text::capped(e.count, available, 4));
    }
}

/// Appends the fan of `poly` (corners in file order) to `triangles`.
fn fan(triangles: &mut Vec<[u32; 3]>, poly: &[u32]) {
    for k in 1..poly.len() - 1 {
        triangles.push([poly[0], poly[k], poly[k + 1]]);
    }
}

/// Marks a strip restart in the corners of a `tristrips` list.
const RESTART: u32 = u32::MAX;

/// Appends the triangles of the strips in `list` (restarts marked [`RESTART`]) to
/// `triangles`: triangle `k` of a strip is its corners `k, k+1, k+2`, with the first two
/// swapped when `k` is odd so every triangle turns the same way; a triangle with a repeated
/// corner (strips are joined by such degenerate triangles) is dropped.
fn strips(triangles: &mut Vec<[u32; 3]>, list: &[u32]) {
    for strip in list.split(|&i| i == RESTART) {
        for (k, w) in strip.windows(3).enumerate() {
            let t = if k % 2 == 0 {
                [w[0], w[1], w[2]]
            } else {
                [w[1], w[0], w[2]]
            };
            if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                triangles.push(t);
            }
        }
    }
}

/// Appends the triangles of one `face` or `tristrips` record.
fn add(triangles: &mut Vec<[u32; 3]>, shape: Option<Shape>, poly: &[u32]) {
    match shape {
        Some(Shape::Polygons) => fan(triangles, poly),
        Some(Shape::Strips) => strips(triangles, poly),
        None => {}
    }
}

/// Checks corner `i` of a face (`strip` false) or a strip, where `-1` is a restart (also
/// 4294967295, `-1` written as a `uint`, never a valid index).
fn corner(i: i64, n: u64, strip: bool) -> Result<u32, String> {
    if strip && (i == -1 || i == u32::MAX as i64) {
        return Ok(RESTART);
    }
    check_index(i, n).map_err(|m| {
        if strip {
            format!("{m}; -1 restarts a strip")
        } else {
            m
        }
    })
}

fn ascii(bytes: &[u8], h: &Header) -> Result<Mesh, ParseError> {
    let mut mesh = Mesh::default();
    let mut lines = Lines::starting_at(&bytes[h.body..], h.body_line);
    let mut poly: Vec<u32> = Vec::new();
    for e in &h.elements {
        if e.props.is_empty() {
            // Nothing to read, however many are declared.
            continue;
        }
        reserve_for(&mut mesh, e, bytes.len() - h.body);
        let mut done = 0u64;
        while done < e.count {
            let Some((no, raw)) = lines.next() else {
                return Err(ParseError::line(
                    lines.last_line().max(h.body_line - 1),
                    format!(
                        "the file ends after {done} of the {} '{}' elements",
                        e.count,
                        text::clip(e.name)
                    ),
                ));
            };
            let line = text::utf8(no, raw)?;
            let mut tok = text::tokens(line);
            if line.trim().is_empty() {
                continue;
            }
            let mut p = [0.0f64; 3];
            poly.clear();
            for &(kind, role) in &e.props {
                match (kind, role) {
                    (Kind::Scalar(_), Role::X | Role::Y | Role::Z) => {
                        let (k, what) = match role {
                            Role::X => (0, "x coordinate"),
                            Role::Y => (1, "y coordinate"),
                            _ => (2, "z coordinate"),
                        };
                        p[k] = text::coordinate(no, tok.next(), what)?;
                    }
                    (Kind::Scalar(_), _) => {
                        tok.next().ok_or_else(|| {
                            ParseError::line(no, "fewer values than the header declares")
                        })?;
                    }
                    (Kind::List { .. }, role) => {
                        let n = text::count(no, tok.next(), "list length")?;
                        let strip = shape(e) == Some(Shape::Strips);
                        if role == Role::Indices {
                            if n < 3 && !strip {
                                return Err(ParseError::line(
                                    no,
                                    format!("a face needs at least 3 vertices, this one has {n}"),
                                ));
                            }
                            for _ in 0..n {
                                let t = tok.next().ok_or_else(|| {
                                    ParseError::line(
                                        no,
                                        format!("the face declares {n} vertices but lists fewer"),
                                    )
                                })?;
                                let i: i64 = t.parse().map_err(|_| {
                                    ParseError::line(
                                        no,
                                        format!(
                                            "vertex index '{}' is not an integer",
                                            text::clip(t)
                                        ),
                                    )
                                })?;
                                poly.push(
                                    corner(i, h.n_vertices, strip)
                                        .map_err(|m| ParseError::line(no, m))?,
                                );
                            }
                        } else {
                            for _ in 0..n {
                                tok.next().ok_or_else(|| {
                                    ParseError::line(
                                        no,
                                        format!("the list declares {n} values but holds fewer"),
                                    )
                                })?;
                            }
                        }
                    }
                }
            }
            if let Some(extra) = tok.next() {
                return Err(ParseError::line(
                    no,
                    format!(
                        "more values than the header declares for '{}' (unexpected '{}')",
                        text::clip(e.name),
                        text::clip(extra)
                    ),
                ));
            }
            if e.name == "vertex" {
                mesh.positions.push(p);
            } else {
                add(&mut mesh.triangles, shape(e), &poly);
            }
            done += 1;
        }
    }
    Ok(mesh)
}

fn check_index(i: i64, n: u64) -> Result<u32, String> {
    if i < 0 || i as u64 >= n {
        Err(format!(
            "vertex index {i} is out of range (the file declares {n} vertices)"
        ))
    } else {
        Ok(i as u32)
    }
}

/// Reads scalars of one byte order from a binary body, checking bounds.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    big: bool,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let s = self.bytes.get(self.pos..self.pos + N)?;
        self.pos += N;
        let mut a: [u8; N] = s.try_into().ok()?;
        if self.big {
            a.reverse();
        }
        Some(a)
    }

    /// A scalar as `f64` (exact for every PLY type).
    fn real(&mut self, s: Scalar) -> Option<f64> {
        Some(match s {
            Scalar::I8 => i8::from_le_bytes(self.take()?) as f64,
            Scalar::U8 => u8::from_le_bytes(self.take()?) as f64,
            Scalar::I16 => i16::from_le_bytes(self.take()?) as f64,
            Scalar::U16 => u16::from_le_bytes(self.take()?) as f64,
            Scalar::I32 => i32::from_le_bytes(self.take()?) as f64,
            Scalar::U32 => u32::from_le_bytes(self.take()?) as f64,
            Scalar::F32 => f32::from_le_bytes(self.take()?) as f64,
            Scalar::F64 => f64::from_le_bytes(self.take()?),
        })
    }

    /// An integer scalar as `i64`.
    fn int(&mut self, s: Scalar) -> Option<i64> {
        Some(match s {
            Scalar::I8 => i8::from_le_bytes(self.take()?) as i64,
            Scalar::U8 => u8::from_le_bytes(self.take()?) as i64,
            Scalar::I16 => i16::from_le_bytes(self.take()?) as i64,
            Scalar::U16 => u16::from_le_bytes(self.take()?) as i64,
            Scalar::I32 => i32::from_le_bytes(self.take()?) as i64,
            Scalar::U32 => u32::from_le_bytes(self.take()?) as i64,
            Scalar::F32 | Scalar::F64 => return None,
        })
    }
}

fn binary(bytes: &[u8], h: &Header, big: bool) -> Result<Mesh, ParseError> {
    let mut mesh = Mesh::default();
    let mut r = Reader {
        bytes,
        pos: h.body,
        big,
    };
    let mut poly: Vec<u32> = Vec::new();
    let eof = |at: usize, e: &Element, done: u64| {
        ParseError::byte(
            at as u64,
            format!(
                "the file ends inside '{}' element {done} of {} ({} bytes in all)",
                text::clip(e.name),
                e.count,
                bytes.len()
            ),
        )
    };
    for e in &h.elements {
        if e.props.is_empty() {
            // Zero bytes each: a declared count of 10^18 must not become a loop.
            continue;
        }
        reserve_for(&mut mesh, e, bytes.len() - h.body);
        for done in 0..e.count {
            let mut p = [0.0f64; 3];
            poly.clear();
            for &(kind, role) in &e.props {
                let at = r.pos;
                match kind {
                    Kind::Scalar(s) => {
                        let v = r.real(s).ok_or_else(|| eof(at, e, done))?;
                        let k = match role {
                            Role::X => 0,
                            Role::Y => 1,
                            Role::Z => 2,
                            _ => continue,
                        };
                        if !v.is_finite() {
                            return Err(ParseError::byte(
                                at as u64,
                                format!("vertex {done} has a non-finite coordinate {v}"),
                            ));
                        }
                        p[k] = v;
                    }
                    Kind::List { count, item } => {
                        let n = r.int(count).ok_or_else(|| eof(at, e, done))?;
                        if n < 0 {
                            return Err(ParseError::byte(
                                at as u64,
                                format!("negative list length {n}"),
                            ));
                        }
                        let n = n as u64;
                        let end = r.pos as u64 + n * item.size() as u64;
                        if end > bytes.len() as u64 {
                            return Err(ParseError::byte(
                                at as u64,
                                format!(
                                    "a list of {n} values at byte {at} runs past the end of the \
                                     file ({} bytes)",
                                    bytes.len()
                                ),
                            ));
                        }
                        let strip = shape(e) == Some(Shape::Strips);
                        if role == Role::Indices {
                            if n < 3 && !strip {
                                return Err(ParseError::byte(
                                    at as u64,
                                    format!("a face needs at least 3 vertices, this one has {n}"),
                                ));
                            }
                            for _ in 0..n {
                                let at = r.pos;
                                let i = r.int(item).ok_or_else(|| eof(at, e, done))?;
                                poly.push(
                                    corner(i, h.n_vertices, strip)
                                        .map_err(|m| ParseError::byte(at as u64, m))?,
                                );
                            }
                        } else {
                            r.pos = end as usize;
                        }
                    }
                }
            }
            if e.name == "vertex" {
                mesh.positions.push(p);
            } else {
                add(&mut mesh.triangles, shape(e), &poly);
            }
        }
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::Location;

    const ASCII: &[u8] = b"ply\nformat ascii 1.0\ncomment hi\nelement vertex 4\nproperty float x\n\
property float y\nproperty float z\nproperty uchar red\nelement face 1\n\
property list uchar int vertex_indices\nproperty int flags\nend_header\n\
0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n4 0 1 2 3 7\n";

    #[test]
    fn ascii_quad_is_fanned_and_extra_properties_skipped() {
        let m = parse(ASCII, &mut Vec::new()).unwrap();
        assert_eq!(m.positions[2], [1.0, 1.0, 0.0]);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn ascii_index_out_of_range_names_line() {
        let bad = String::from_utf8(ASCII.to_vec())
            .unwrap()
            .replace("4 0 1 2 3 7", "3 0 1 9 7");
        let e = parse(bad.as_bytes(), &mut Vec::new()).unwrap_err();
        assert_eq!(e.at, Location::Line(17));
        assert!(
            e.message.contains("index 9 is out of range"),
            "{}",
            e.message
        );
    }

    #[test]
    fn big_endian_binary() {
        let mut b = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\n\
property double y\nproperty double z\nelement face 1\nproperty list uchar uint vertex_indices\n\
end_header\n"
            .to_vec();
        for v in [0.0f64, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.5] {
            b.extend_from_slice(&v.to_be_bytes());
        }
        b.push(3);
        for i in [0u32, 1, 2] {
            b.extend_from_slice(&i.to_be_bytes());
        }
        let m = parse(&b, &mut Vec::new()).unwrap();
        assert_eq!(m.positions[2], [0.0, 1.0, 0.5]);
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        b.truncate(b.len() - 2);
        let e = parse(&b, &mut Vec::new()).unwrap_err();
        assert!(matches!(e.at, Location::Byte(_)), "{e}");
    }

    #[test]
    fn strips_restart_flip_and_drop_joins() {
        let mut t = Vec::new();
        // 0 1 2 3 4: (0 1 2), (2 1 3) flipped, (2 3 4); restart; 5 6 7 7 8: the two joining
        // triangles with the repeated 7 dropped.
        strips(&mut t, &[0, 1, 2, 3, 4, RESTART, 5, 6, 7, 7, 8, 9]);
        assert_eq!(
            t,
            vec![[0, 1, 2], [2, 1, 3], [2, 3, 4], [5, 6, 7], [8, 7, 9]]
        );
    }

    #[test]
    fn unknown_header_line_is_a_warning() {
        let s = String::from_utf8(ASCII.to_vec())
            .unwrap()
            .replace("comment hi", "Created by a tool\nCreated again");
        let mut w = Vec::new();
        let m = parse(s.as_bytes(), &mut w).unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("skipped 2 PLY header lines")
                && w[0].contains("'Created' x2 (first at line 3)"),
            "{w:?}"
        );
    }
}
