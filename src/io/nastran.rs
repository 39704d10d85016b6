//! Nastran bulk data: the CATIA `.dat` mesh the paper used, and `.nas` / `.bdf` files.
//!
//! Read: `GRID` (small field) and `GRID*` (large field) points, and the shell elements `CTRIA3`,
//! `CTRIAR`, `CTRIA6` (corners only) as triangles and `CQUAD4`, `CQUADR`, `CQUAD8` (corners
//! only) split into two triangles along G1-G3. Every other card is ignored.
//!
//! Formats: small field (8-character fields, continuation lines marked `+` or with a blank
//! name field), large field (name ending in `*`, 16-character fields, continuation lines
//! marked `*`) and free field (comma separated; `GRID*` free-field lines carry four fields).
//! Continuation lines are taken to follow their parent card. `$` starts a comment. Reals may
//! use Nastran's implicit exponent: `7.0-3` is 7.0e-3, `1.+2` is 100; `D` exponents are read as
//! `E`. A blank GRID coordinate is 0.0 (the Nastran default). When a `BEGIN BULK` line is
//! present, everything before it (executive and case control) is skipped; `ENDDATA` ends the
//! data.
//!
//! Vertices are numbered in order of appearance of the GRID cards (report-v1); elements refer
//! to GRID ids, which are mapped after the whole file is read (bulk data is unordered), so an
//! element may precede its points. Only the basic coordinate system is supported for point
//! positions: a nonzero `CP` is refused. `CD` (the displacement system) does not move a point
//! and is ignored.

use super::ParseError;
use super::text::{self, Lines};
use crate::mesh::Mesh;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;

/// Longest field we keep (free-field reals can be longer than the 16 columns of large field).
const FIELD_MAX: usize = 40;

/// One field of a card: its text (trimmed later) and its line.
#[derive(Clone, Copy)]
struct Field {
    buf: [u8; FIELD_MAX],
    len: usize,
    /// The text did not fit in `buf`.
    overflow: bool,
    line: usize,
}

impl Field {
    const EMPTY: Field = Field {
        buf: [0; FIELD_MAX],
        len: 0,
        overflow: false,
        line: 0,
    };

    fn push(&mut self, b: u8) {
        if self.len < FIELD_MAX {
            self.buf[self.len] = b;
            self.len += 1;
        } else {
            self.overflow = true;
        }
    }

    fn text(&self) -> &[u8] {
        self.buf[..self.len].trim_ascii()
    }

    fn shown(&self) -> String {
        String::from_utf8_lossy(self.text()).into_owned()
    }
}

/// The cards we read.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Grid,
    Tria,
    Quad,
    Other,
}

/// A card being assembled from its first line and its continuations: the first eight data
/// fields are all we read.
struct Card {
    kind: Kind,
    name: [u8; 8],
    name_len: usize,
    large: bool,
    line: usize,
    fields: [Field; 8],
    /// Positions filled so far (blank fields count: they are positional).
    filled: usize,
    /// Whether a card is being assembled.
    open: bool,
}

impl Card {
    fn name(&self) -> String {
        String::from_utf8_lossy(&self.name[..self.name_len]).into_owned()
    }
}

/// Splits the fixed-format `line` into its name field (columns 1-8) and `n` data fields of
/// `width` columns, appending the data fields to `card` from position `card.filled`. Tabs
/// advance to the next multiple of 8 columns.
fn fixed_fields(line: &[u8], no: usize, width: usize, n: usize, card: &mut Card) {
    let start = card.filled;
    for k in 0..n {
        if start + k < 8 {
            card.fields[start + k] = Field {
                line: no,
                ..Field::EMPTY
            };
        }
    }
    let mut col = 0usize;
    for &b in line {
        let index = if col < 8 { 0 } else { 1 + (col - 8) / width };
        if index > n {
            break;
        }
        if b == b'\t' {
            col = (col / 8 + 1) * 8;
            continue;
        }
        if index > 0 && start + index - 1 < 8 {
            card.fields[start + index - 1].push(b);
        }
        col += 1;
    }
    card.filled = (start + n).min(8);
}

/// Splits the free-format `line` at commas: the first part is the name or continuation
/// marker, then `n` data fields (missing ones blank, extra ones ignored).
fn free_fields(line: &[u8], no: usize, n: usize, card: &mut Card) {
    let start = card.filled;
    let mut parts = line.split(|&b| b == b',');
    parts.next(); // the name or continuation marker
    for k in 0..n {
        let part = parts.next().unwrap_or(b"");
        if start + k < 8 {
            let f = &mut card.fields[start + k];
            *f = Field {
                line: no,
                ..Field::EMPTY
            };
            for &b in part {
                f.push(b);
            }
        }
    }
    card.filled = (start + n).min(8);
}

/// Parses a Nastran real: `[sign] mantissa [exponent]` where the exponent is `E`/`D` with an
/// optional sign, or just a sign (the implicit form `7.0-3`). Integers are accepted as reals.
pub(crate) fn real(s: &[u8]) -> Option<f64> {
    let mut buf = [0u8; FIELD_MAX + 2];
    let mut n = 0;
    let mut i = 0;
    let mut put = |b: u8, n: &mut usize| {
        buf[*n] = b;
        *n += 1;
    };
    if s.len() > FIELD_MAX {
        return None;
    }
    if let Some(&c @ (b'+' | b'-')) = s.first() {
        put(c, &mut n);
        i = 1;
    }
    let mut digits = 0;
    let mut dot = false;
    while i < s.len() {
        match s[i] {
            c @ b'0'..=b'9' => {
                put(c, &mut n);
                digits += 1;
            }
            b'.' if !dot => {
                put(b'.', &mut n);
                dot = true;
            }
            _ => break,
        }
        i += 1;
    }
    if digits == 0 {
        return None;
    }
    if i < s.len() {
        match s[i] {
            b'E' | b'e' | b'D' | b'd' => i += 1,
            b'+' | b'-' => {}
            _ => return None,
        }
        put(b'e', &mut n);
        if let Some(&c @ (b'+' | b'-')) = s.get(i) {
            put(c, &mut n);
            i += 1;
        }
        let exp_start = i;
        while i < s.len() && s[i].is_ascii_digit() {
            put(s[i], &mut n);
            i += 1;
        }
        if i == exp_start || i < s.len() {
            return None;
        }
    }
    let text = std::str::from_utf8(&buf[..n]).ok()?;
    let v: f64 = text.parse().ok()?;
    v.is_finite().then_some(v)
}

/// Parses a Nastran integer.
fn int(s: &[u8]) -> Option<i64> {
    std::str::from_utf8(s).ok()?.parse().ok()
}

/// What the reader has collected.
#[derive(Default)]
struct Model {
    positions: Vec<[f64; 3]>,
    /// Line of each GRID, for duplicate-id errors.
    grid_lines: Vec<usize>,
    ids: HashMap<i64, u32, BuildHasherDefault<text::FastHasher>>,
    /// Triangles by GRID id, with the line of their element.
    elements: Vec<([i64; 3], usize)>,
}

impl Model {
    fn finish_card(&mut self, card: &Card) -> Result<(), ParseError> {
        if !card.open || card.kind == Kind::Other {
            return Ok(());
        }
        let f = &card.fields;
        // Only errors need the name as text.
        let name = || card.name();
        let too_long = |k: usize| {
            ParseError::line(
                f[k].line,
                format!(
                    "{} field {} is longer than {FIELD_MAX} characters",
                    name(),
                    k + 2
                ),
            )
        };
        let int_field = |k: usize, what: &str| -> Result<i64, ParseError> {
            if f[k].overflow {
                return Err(too_long(k));
            }
            let t = f[k].text();
            if t.is_empty() {
                return Err(ParseError::line(
                    card.line,
                    format!("{} lacks {what} (field {})", name(), k + 2),
                ));
            }
            int(t).ok_or_else(|| {
                ParseError::line(
                    f[k].line,
                    format!(
                        "{} card: {what} '{}' is not an integer",
                        name(),
                        f[k].shown()
                    ),
                )
            })
        };
        match card.kind {
            Kind::Grid => {
                let id = int_field(0, "the grid id")?;
                let cp_text = f[1].text();
                if !cp_text.is_empty() {
                    let cp = int_field(1, "the coordinate system CP")?;
                    if cp != 0 {
                        return Err(ParseError::line(
                            f[1].line,
                            format!(
                                "GRID {id} is given in coordinate system CP={cp}; only the \
                                 basic system (0 or blank) is supported"
                            ),
                        ));
                    }
                }
                let mut p = [0.0; 3];
                for k in 0..3 {
                    let fk = &f[2 + k];
                    if fk.overflow {
                        return Err(too_long(2 + k));
                    }
                    let t = fk.text();
                    if !t.is_empty() {
                        p[k] = real(t).ok_or_else(|| {
                            ParseError::line(
                                fk.line,
                                format!(
                                    "GRID {id} coordinate X{} '{}' is not a finite Nastran real",
                                    k + 1,
                                    fk.shown()
                                ),
                            )
                        })?;
                    }
                }
                let index = self.positions.len();
                if index >= u32::MAX as usize {
                    return Err(ParseError::line(
                        card.line,
                        "more GRID points than this tool addresses (2^32 - 1)",
                    ));
                }
                if let Some(&first) = self.ids.get(&id) {
                    return Err(ParseError::line(
                        card.line,
                        format!(
                            "GRID {id} is defined twice (first at line {})",
                            self.grid_lines[first as usize]
                        ),
                    ));
                }
                self.ids.insert(id, index as u32);
                self.positions.push(p);
                self.grid_lines.push(card.line);
            }
            Kind::Tria | Kind::Quad => {
                int_field(0, "the element id")?;
                let corners = if card.kind == Kind::Tria { 3 } else { 4 };
                let mut g = [0i64; 4];
                for k in 0..corners {
                    g[k] = int_field(2 + k, ["grid G1", "grid G2", "grid G3", "grid G4"][k])?;
                }
                self.elements.push(([g[0], g[1], g[2]], card.line));
                if corners == 4 {
                    self.elements.push(([g[0], g[2], g[3]], card.line));
                }
            }
            Kind::Other => {}
        }
        Ok(())
    }
}

/// The number of the line after `BEGIN BULK`, or 1 when there is none.
fn bulk_start(bytes: &[u8]) -> usize {
    for (no, line) in Lines::new(bytes) {
        let t = line.trim_ascii_start();
        if t.len() >= 5 && t[..5].eq_ignore_ascii_case(b"BEGIN") {
            let rest = t[5..].trim_ascii_start();
            if rest.len() >= 4 && rest[..4].eq_ignore_ascii_case(b"BULK") {
                return no + 1;
            }
        }
    }
    1
}

/// Whether `line` starts a card we recognise as Nastran (for format detection).
pub(crate) fn looks_like_card(line: &[u8]) -> bool {
    for word in [
        &b"GRID"[..],
        b"CTRIA3",
        b"CQUAD4",
        b"BEGIN BULK",
        b"CEND",
        b"ENDDATA",
    ] {
        if line.len() >= word.len() && line[..word.len()].eq_ignore_ascii_case(word) {
            match line.get(word.len()) {
                None | Some(b' ' | b',' | b'*' | b'\t') => return true,
                _ => {}
            }
        }
    }
    false
}

/// Parses Nastran bulk data.
pub fn parse(bytes: &[u8]) -> Result<Mesh, ParseError> {
    let first = bulk_start(bytes);
    let mut model = Model::default();
    let mut card = Card {
        kind: Kind::Other,
        name: [0; 8],
        name_len: 0,
        large: false,
        line: 0,
        fields: [Field::EMPTY; 8],
        filled: 0,
        open: false,
    };
    let mut lines = Lines::new(bytes);
    for (no, raw) in &mut lines {
        if no < first {
            continue;
        }
        let raw = text::strip_comment(raw, b'$');
        if raw.trim_ascii().is_empty() {
            continue;
        }
        text::utf8(no, raw)?;
        let free = raw.contains(&b',');
        // The name field: before the first comma (free field), else columns 1-8 up to a tab.
        let head: &[u8] = if free {
            raw.split(|&b| b == b',').next().unwrap_or(b"")
        } else {
            let end = raw.len().min(8);
            let end = raw[..end].iter().position(|&b| b == b'\t').unwrap_or(end);
            &raw[..end]
        };
        let head = head.trim_ascii();
        let marker = head.first().copied();
        if head.is_empty() || matches!(marker, Some(b'+' | b'*')) {
            if !card.open {
                return Err(ParseError::line(
                    no,
                    "a continuation line without a card before it",
                ));
            }
            let large = match marker {
                Some(b'*') => true,
                Some(b'+') => false,
                _ => card.large,
            };
            let (width, n) = if large { (16, 4) } else { (8, 8) };
            if card.kind != Kind::Other {
                if free {
                    free_fields(raw, no, n, &mut card);
                } else {
                    fixed_fields(raw, no, width, n, &mut card);
                }
            }
            continue;
        }
        model.finish_card(&card)?;
        // A new card.
        card.filled = 0;
        let large = head.ends_with(b"*");
        let bare = head.strip_suffix(b"*").unwrap_or(head);
        let is = |word: &[u8]| bare.eq_ignore_ascii_case(word);
        let kind = if is(b"GRID") {
            Kind::Grid
        } else if is(b"CTRIA3") || is(b"CTRIAR") || is(b"CTRIA6") {
            Kind::Tria
        } else if is(b"CQUAD4") || is(b"CQUADR") || is(b"CQUAD8") {
            Kind::Quad
        } else if is(b"ENDDATA") {
            card.open = false;
            break;
        } else if is(b"INCLUDE") {
            return Err(ParseError::line(
                no,
                "INCLUDE is not supported: merge the included file into this one",
            ));
        } else {
            Kind::Other
        };
        card.kind = kind;
        card.large = large;
        card.line = no;
        card.open = true;
        card.name_len = bare.len().min(8);
        card.name[..card.name_len].copy_from_slice(&bare[..card.name_len]);
        card.name[..card.name_len].make_ascii_uppercase();
        if kind != Kind::Other {
            let (width, n) = if large { (16, 4) } else { (8, 8) };
            if free {
                free_fields(raw, no, n, &mut card);
            } else {
                fixed_fields(raw, no, width, n, &mut card);
            }
        }
    }
    model.finish_card(&card)?;
    let Model {
        positions,
        ids,
        elements,
        ..
    } = model;
    let mut triangles = Vec::with_capacity(elements.len());
    for (g, line) in elements {
        let mut t = [0u32; 3];
        for k in 0..3 {
            t[k] = *ids.get(&g[k]).ok_or_else(|| {
                ParseError::line(
                    line,
                    format!("element refers to GRID {} which is not defined", g[k]),
                )
            })?;
        }
        triangles.push(t);
    }
    Ok(Mesh::new(positions, triangles))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::Location;

    #[test]
    fn implicit_exponents() {
        assert_eq!(real(b"7.0-3"), Some(7.0e-3));
        assert_eq!(real(b"1.+2"), Some(100.0));
        assert_eq!(real(b"-.5+1"), Some(-5.0));
        assert_eq!(real(b"1.5E-2"), Some(1.5e-2));
        assert_eq!(real(b"1.5D+2"), Some(150.0));
        assert_eq!(real(b"2.5e3"), Some(2500.0));
        assert_eq!(real(b"3"), Some(3.0));
        assert_eq!(real(b"1.0-"), None);
        assert_eq!(real(b"1.0-3.5"), None);
        assert_eq!(real(b"1.0--3"), None);
        assert_eq!(real(b"."), None);
        assert_eq!(real(b"1.0E"), None);
        assert_eq!(real(b"1e999"), None);
    }

    #[test]
    fn small_large_and_free_give_the_same_points() {
        let small = b"BEGIN BULK\nGRID           7       0     1.0    2.-1   3.5+1\n\
GRID           9              0.      1.      0.\nGRID          11              1.      1.      0.\n\
CTRIA3         1       1       7       9      11\nENDDATA\n";
        let large = format!(
            "$ large field\n{:<8}{:>16}{:>16}{:>16}{:>16}\n{:<8}{:>16}\n\
             {:<8}{:>16}{:>16}{:>16}{:>16}\n{:<8}{:>16}\nGRID,11,,1.,1.,0.\nCTRIA3,1,1,7,9,11\n",
            "GRID*", 7, 0, "1.0", "2.-1", "*", "3.5+1", "GRID*", 9, "", "0.", "1.", "*", "0."
        );
        let large = large.as_bytes();
        let a = parse(small).unwrap();
        let b = parse(large).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.positions[0], [1.0, 0.2, 35.0]);
        assert_eq!(a.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn unknown_grid_names_the_element_line() {
        let s = b"GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\n$ c\nCTRIA3,5,1,1,2,3\n";
        let e = parse(s).unwrap_err();
        assert_eq!(e.at, Location::Line(4));
        assert!(e.message.contains("GRID 3 which is not defined"));
    }
}
