//! Nastran bulk data: the CATIA `.dat` mesh the paper used, and `.nas` / `.bdf` files.
//!
//! Read: `GRID` (small field) and `GRID*` (large field) points, the shell elements `CTRIA3`,
//! `CTRIAR`, `CTRIA6` (corners only) as triangles and `CQUAD4`, `CQUADR`, `CQUAD8` (corners
//! only) split into two triangles along G1-G3, and the coordinate systems `CORD2R`, `CORD2C`,
//! `CORD2S` (origin A, a point B on the z axis and a point C in the xz plane, given in system
//! RID) and `CORD1R`, `CORD1C`, `CORD1S` (the same three points as GRIDs; two systems a card).
//! Every other card is ignored.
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
//! element may precede its points. A GRID given in a local system (`CP` not 0) is converted to
//! basic coordinates: rectangular `(x, y, z)`, cylindrical `(R, theta, z)` or spherical
//! `(R, theta, phi)` (angles in degrees, theta from the z axis for spherical) in the system's
//! axes, systems defined in other systems (RID, or a CORD1's GRIDs in a local system) resolved
//! to any depth; an undefined system, a cycle or collinear defining points is an error naming
//! the line. `CD` (the displacement system) does not move a point and is ignored.
//!
//! Superelement partitions (`BEGIN BULK SUPER=n`, `BEGIN SUPER=n`) have GRID ids and
//! coordinate systems of their own: each partition is read as its own set of ids, so each
//! becomes its own component of the mesh (with a warning). Other partitions (`AUXMODEL`, ...)
//! are refused. Replication (`=`, `==`, `=(n)`, `*n` increments) of a card we read is refused,
//! naming the line: exporters write cards out, the increment rules differ between Nastran
//! dialects, and a wrong guess would put points silently in the wrong place; replicating a card
//! we ignore changes nothing and is ignored with it.

use super::ParseError;
use super::text::{self, Lines};
use crate::mesh::Mesh;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;

/// Longest field we keep (free-field reals can be longer than the 16 columns of large field).
const FIELD_MAX: usize = 40;

/// Data fields of a card we keep: CORD2R and its kin take 11.
const FIELDS: usize = 16;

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

/// The fields of a card, those not filled by its lines blank.
struct Filled<'a> {
    fields: &'a [Field; FIELDS],
    filled: usize,
}

static BLANK: Field = Field::EMPTY;

impl std::ops::Index<usize> for Filled<'_> {
    type Output = Field;
    fn index(&self, k: usize) -> &Field {
        if k < self.filled {
            &self.fields[k]
        } else {
            &BLANK
        }
    }
}

/// The type of a coordinate system.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Sys {
    Rectangular,
    Cylindrical,
    Spherical,
}

/// The cards we read.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Grid,
    Tria,
    Quad,
    /// CORD2R, CORD2C, CORD2S.
    Cord2(Sys),
    /// CORD1R, CORD1C, CORD1S.
    Cord1(Sys),
    Other,
}

/// A card being assembled from its first line and its continuations: the first [`FIELDS`]
/// data fields are all we read.
struct Card {
    kind: Kind,
    name: [u8; 8],
    name_len: usize,
    large: bool,
    line: usize,
    fields: [Field; FIELDS],
    /// Positions filled so far (blank fields count: they are positional).
    filled: usize,
    /// Whether a card is being assembled.
    open: bool,
    /// The line of a replicated field (`=`, `==`, `*n`), if any.
    replicated: Option<usize>,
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
        if start + k < FIELDS {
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
        if index > 0 && start + index - 1 < FIELDS {
            card.fields[start + index - 1].push(b);
        }
        col += 1;
    }
    card.filled = (start + n).min(FIELDS);
    note_replication(card, start, n);
}

/// Notes in `card` a replication field among its fields `start..start + n`: `=`, `==`, or an
/// increment `*n` / `*(n)` (no real or integer starts so).
fn note_replication(card: &mut Card, start: usize, n: usize) {
    if card.replicated.is_some() {
        return;
    }
    for f in &card.fields[start.min(FIELDS)..(start + n).min(FIELDS)] {
        let t = f.text();
        let increment = matches!(t, [b'*', b'0'..=b'9' | b'(' | b'.' | b'+' | b'-', ..]);
        if t == b"=" || t == b"==" || increment {
            card.replicated = Some(f.line);
            return;
        }
    }
}

/// Splits the free-format `line` at commas: the first part is the name or continuation
/// marker, then `n` data fields (missing ones blank, extra ones ignored).
fn free_fields(line: &[u8], no: usize, n: usize, card: &mut Card) {
    let start = card.filled;
    let mut parts = line.split(|&b| b == b',');
    parts.next(); // the name or continuation marker
    for k in 0..n {
        let part = parts.next().unwrap_or(b"");
        if start + k < FIELDS {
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
    card.filled = (start + n).min(FIELDS);
    note_replication(card, start, n);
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

type Map<K, V> = HashMap<K, V, BuildHasherDefault<text::FastHasher>>;

/// The partition of the main bulk data; a superelement's is its number `n >= 0`.
const MAIN: i64 = -1;

/// Deepest nesting of coordinate systems followed (a system defined in a system ...).
const MAX_NEST: usize = 256;

/// How a coordinate system is defined by its card.
#[derive(Clone, Copy)]
enum Def {
    /// CORD2x: points A (origin), B (on the z axis), C (in the xz plane) in system `rid`.
    Points { rid: i64, abc: [[f64; 3]; 3] },
    /// CORD1x: the same three points as GRIDs.
    Grids([i64; 3]),
}

/// A coordinate system card.
#[derive(Clone, Copy)]
struct SysCard {
    sys: Sys,
    def: Def,
    line: usize,
}

impl SysCard {
    fn name(&self) -> &'static str {
        let cord2 = matches!(self.def, Def::Points { .. });
        match (cord2, self.sys) {
            (true, Sys::Rectangular) => "CORD2R",
            (true, Sys::Cylindrical) => "CORD2C",
            (true, Sys::Spherical) => "CORD2S",
            (false, Sys::Rectangular) => "CORD1R",
            (false, Sys::Cylindrical) => "CORD1C",
            (false, Sys::Spherical) => "CORD1S",
        }
    }
}

/// A GRID given in a local system.
struct Local {
    index: u32,
    part: i64,
    id: i64,
    cp: i64,
    /// The line of its CP field.
    line: usize,
}

/// What the reader has collected.
#[derive(Default)]
struct Model {
    /// GRID positions as written (in their CP system until converted).
    positions: Vec<[f64; 3]>,
    /// Line of each GRID, for duplicate-id errors.
    grid_lines: Vec<usize>,
    /// GRID index by partition and id.
    ids: Map<(i64, i64), u32>,
    /// The GRIDs given in a local system, in file order.
    locals: Vec<Local>,
    /// Coordinate systems by partition and id.
    systems: Map<(i64, i64), SysCard>,
    /// Triangles by GRID id, with the line and partition of their element.
    elements: Vec<([i64; 3], usize, i64)>,
    /// The partition being read.
    part: i64,
    /// Superelement partitions, with the line of their first BEGIN, in file order.
    parts: Vec<(i64, usize)>,
    /// The same, as a set.
    parts_seen: std::collections::HashSet<i64, BuildHasherDefault<text::FastHasher>>,
}

/// `v` scaled to unit length, unless it is shorter than `1e-12 scale` (or not finite).
/// Scaled by its largest component first, so huge coordinates do not overflow.
fn unit(v: [f64; 3], scale: f64) -> Option<[f64; 3]> {
    let m = amax(v);
    if !(m.is_finite() && m > 0.0) {
        return None;
    }
    let w = v.map(|x| x / m);
    let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    (m * n > 1e-12 * scale).then(|| w.map(|x| x / n))
}

/// The largest absolute component of `a`.
fn amax(a: [f64; 3]) -> f64 {
    a[0].abs().max(a[1].abs()).max(a[2].abs())
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A coordinate system in basic coordinates: its type, origin and unit axes.
#[derive(Clone, Copy, Debug)]
struct Frame {
    sys: Sys,
    origin: [f64; 3],
    axes: [[f64; 3]; 3],
}

impl Frame {
    const BASIC: Frame = Frame {
        sys: Sys::Rectangular,
        origin: [0.0; 3],
        axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };

    /// The system of `sys` with origin `a`, z axis towards `b` and xz plane through `c`
    /// (basic coordinates): `e3 = (b - a) / |b - a|`, `e2 = e3 x (c - a)` normalised,
    /// `e1 = e2 x e3`. `None` when the points coincide or are collinear.
    fn from_points(sys: Sys, [a, b, c]: [[f64; 3]; 3]) -> Option<Frame> {
        let e3 = unit(sub(b, a), amax(a).max(amax(b)))?;
        let ac = sub(c, a);
        let e2 = unit(cross(e3, ac), amax(ac))?;
        let e1 = cross(e2, e3);
        Some(Frame {
            sys,
            origin: a,
            axes: [e1, e2, e3],
        })
    }

    /// Basic coordinates of the point with coordinates `p` in this system: `(x, y, z)`,
    /// `(R, theta, z)` or `(R, theta, phi)`, angles in degrees.
    fn basic(&self, p: [f64; 3]) -> [f64; 3] {
        let q = match self.sys {
            Sys::Rectangular => p,
            Sys::Cylindrical => {
                let t = p[1].to_radians();
                [p[0] * t.cos(), p[0] * t.sin(), p[2]]
            }
            Sys::Spherical => {
                let (t, f) = (p[1].to_radians(), p[2].to_radians());
                [
                    p[0] * t.sin() * f.cos(),
                    p[0] * t.sin() * f.sin(),
                    p[0] * t.cos(),
                ]
            }
        };
        let mut out = self.origin;
        for (axis, &qk) in self.axes.iter().zip(&q) {
            for c in 0..3 {
                out[c] += qk * axis[c];
            }
        }
        out
    }
}

/// Resolves coordinate systems to basic, each once, following the systems (and GRIDs) they
/// are defined in.
struct Resolver<'m> {
    model: &'m Model,
    frames: Map<(i64, i64), Frame>,
    /// Systems being resolved, outermost first: one met again is a cycle.
    stack: Vec<(i64, i64)>,
    /// Index into `model.locals` by GRID index.
    local_of: Map<u32, usize>,
}

impl Resolver<'_> {
    /// System `cid` of partition `part`, `None` when no card defines it.
    fn frame(&mut self, part: i64, cid: i64) -> Result<Option<Frame>, ParseError> {
        if cid == 0 {
            return Ok(Some(Frame::BASIC));
        }
        let key = (part, cid);
        if let Some(f) = self.frames.get(&key) {
            return Ok(Some(*f));
        }
        let Some(card) = self.model.systems.get(&key).copied() else {
            return Ok(None);
        };
        let name = card.name();
        if let Some(at) = self.stack.iter().position(|k| *k == key) {
            let chain: Vec<String> = self.stack[at..]
                .iter()
                .map(|k| k.1.to_string())
                .chain([cid.to_string()])
                .collect();
            return Err(ParseError::line(
                card.line,
                format!(
                    "{name} {cid} is defined through itself (systems {})",
                    chain.join(" -> ")
                ),
            ));
        }
        if self.stack.len() >= MAX_NEST {
            return Err(ParseError::line(
                card.line,
                format!("{name} {cid}: coordinate systems nested more than {MAX_NEST} deep"),
            ));
        }
        self.stack.push(key);
        let points = match card.def {
            Def::Points { rid, abc } => {
                let r = self.frame(part, rid)?.ok_or_else(|| {
                    ParseError::line(
                        card.line,
                        format!(
                            "{name} {cid} is defined in coordinate system RID={rid}, which no \
                             CORD2R/C/S or CORD1R/C/S card defines"
                        ),
                    )
                })?;
                abc.map(|p| r.basic(p))
            }
            Def::Grids(g) => {
                let mut points = [[0.0; 3]; 3];
                for k in 0..3 {
                    let index = *self.model.ids.get(&(part, g[k])).ok_or_else(|| {
                        ParseError::line(
                            card.line,
                            format!("{name} {cid} refers to GRID {} which is not defined", g[k]),
                        )
                    })?;
                    points[k] = self.grid(index)?;
                }
                points
            }
        };
        self.stack.pop();
        let frame = Frame::from_points(card.sys, points).ok_or_else(|| {
            ParseError::line(
                card.line,
                format!(
                    "{name} {cid}: its points A, B and C (origin, z axis, xz plane) coincide or \
                     are collinear, so they define no axes"
                ),
            )
        })?;
        self.frames.insert(key, frame);
        Ok(Some(frame))
    }

    /// Basic coordinates of GRID `index`.
    fn grid(&mut self, index: u32) -> Result<[f64; 3], ParseError> {
        let p = self.model.positions[index as usize];
        let Some(&k) = self.local_of.get(&index) else {
            return Ok(p);
        };
        let l = &self.model.locals[k];
        let frame = self.frame(l.part, l.cp)?.ok_or_else(|| {
            ParseError::line(
                l.line,
                format!(
                    "GRID {} is given in coordinate system CP={}, which no CORD2R/C/S or \
                     CORD1R/C/S card defines{}",
                    l.id,
                    l.cp,
                    in_part(l.part)
                ),
            )
        })?;
        Ok(frame.basic(p))
    }
}

/// " in superelement n" for a partition other than the main bulk data.
fn in_part(part: i64) -> String {
    if part == MAIN {
        String::new()
    } else {
        format!(" in superelement {part}")
    }
}

impl Model {
    fn finish_card(&mut self, card: &Card) -> Result<(), ParseError> {
        if !card.open || card.kind == Kind::Other {
            return Ok(());
        }
        // Fields past those filled are blank, whatever an earlier card left there.
        let f = Filled {
            fields: &card.fields,
            filled: card.filled,
        };
        // Only errors need the name as text.
        let name = || card.name();
        if let Some(line) = card.replicated {
            return Err(ParseError::line(
                line,
                format!(
                    "{} card: replication fields ('=', '==', '*n') are not supported; write the \
                     values out",
                    name()
                ),
            ));
        }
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
        // An integer that defaults to 0 when blank.
        let int_or_zero = |k: usize, what: &str| -> Result<i64, ParseError> {
            if f[k].text().is_empty() && !f[k].overflow {
                Ok(0)
            } else {
                int_field(k, what)
            }
        };
        // A real that defaults to 0.0 when blank; `what` names it ("GRID 7 coordinate X1").
        let real_field = |k: usize, what: &dyn Fn() -> String| -> Result<f64, ParseError> {
            let fk = &f[k];
            if fk.overflow {
                return Err(too_long(k));
            }
            let t = fk.text();
            if t.is_empty() {
                return Ok(0.0);
            }
            real(t).ok_or_else(|| {
                ParseError::line(
                    fk.line,
                    format!("{} '{}' is not a finite Nastran real", what(), fk.shown()),
                )
            })
        };
        let part = self.part;
        let mut define = |cid: i64, sys: SysCard, name: &str| -> Result<(), ParseError> {
            if cid <= 0 {
                return Err(ParseError::line(
                    sys.line,
                    format!("{name}: coordinate system id {cid} must be positive (0 is basic)"),
                ));
            }
            if let Some(first) = self.systems.insert((part, cid), sys) {
                return Err(ParseError::line(
                    sys.line,
                    format!(
                        "coordinate system {cid} is defined twice (first at line {}){}",
                        first.line,
                        in_part(part)
                    ),
                ));
            }
            Ok(())
        };
        match card.kind {
            Kind::Grid => {
                let id = int_field(0, "the grid id")?;
                let cp = int_or_zero(1, "the coordinate system CP")?;
                let mut p = [0.0; 3];
                for k in 0..3 {
                    p[k] = real_field(2 + k, &|| format!("GRID {id} coordinate X{}", k + 1))?;
                }
                let index = self.positions.len();
                if index >= u32::MAX as usize {
                    return Err(ParseError::line(
                        card.line,
                        "more GRID points than this tool addresses (2^32 - 1)",
                    ));
                }
                if let Some(&first) = self.ids.get(&(part, id)) {
                    return Err(ParseError::line(
                        card.line,
                        format!(
                            "GRID {id} is defined twice (first at line {}){}",
                            self.grid_lines[first as usize],
                            in_part(part)
                        ),
                    ));
                }
                if cp != 0 {
                    self.locals.push(Local {
                        index: index as u32,
                        part,
                        id,
                        cp,
                        line: f[1].line,
                    });
                }
                self.ids.insert((part, id), index as u32);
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
                self.elements.push(([g[0], g[1], g[2]], card.line, part));
                if corners == 4 {
                    self.elements.push(([g[0], g[2], g[3]], card.line, part));
                }
            }
            Kind::Cord2(sys) => {
                let cid = int_field(0, "the coordinate system id")?;
                let rid = int_or_zero(1, "the reference system RID")?;
                let mut abc = [[0.0; 3]; 3];
                for (k, point) in abc.iter_mut().enumerate() {
                    for (c, x) in point.iter_mut().enumerate() {
                        *x = real_field(2 + 3 * k + c, &|| {
                            format!("{} {cid} {}{}", name(), ["A", "B", "C"][k], c + 1)
                        })?;
                    }
                }
                let sys = SysCard {
                    sys,
                    def: Def::Points { rid, abc },
                    line: card.line,
                };
                define(cid, sys, &name())?;
            }
            Kind::Cord1(sys) => {
                // One or two systems: CIDA G1A G2A G3A [CIDB G1B G2B G3B].
                for first in [0, 4] {
                    if first == 4 && f[4].text().is_empty() && !f[4].overflow {
                        break;
                    }
                    let cid = int_field(first, "the coordinate system id")?;
                    let mut g = [0; 3];
                    for k in 0..3 {
                        g[k] = int_field(first + 1 + k, ["grid G1", "grid G2", "grid G3"][k])?;
                    }
                    let sys = SysCard {
                        sys,
                        def: Def::Grids(g),
                        line: card.line,
                    };
                    define(cid, sys, &name())?;
                }
            }
            Kind::Other => {}
        }
        Ok(())
    }

    /// Converts the GRIDs given in local systems to basic coordinates.
    fn convert_to_basic(&mut self) -> Result<(), ParseError> {
        if self.locals.is_empty() {
            return Ok(());
        }
        let mut r = Resolver {
            model: self,
            frames: Map::default(),
            stack: Vec::new(),
            local_of: self
                .locals
                .iter()
                .enumerate()
                .map(|(k, l)| (l.index, k))
                .collect(),
        };
        let mut basic = Vec::with_capacity(self.locals.len());
        for l in &self.locals {
            let p = r.grid(l.index)?;
            if !p.iter().all(|c| c.is_finite()) {
                return Err(ParseError::line(
                    l.line,
                    format!(
                        "GRID {} in coordinate system CP={} lands outside the range of finite \
                         numbers",
                        l.id, l.cp
                    ),
                ));
            }
            basic.push((l.index, p));
        }
        for (index, p) in basic {
            self.positions[index as usize] = p;
        }
        Ok(())
    }
}

/// The number of the first `BEGIN` line (`BEGIN BULK`, `BEGIN SUPER=n`), or 1 when there is
/// none.
fn bulk_start(bytes: &[u8]) -> usize {
    for (no, line) in Lines::new(bytes) {
        if begin(line).is_some() {
            return no;
        }
    }
    1
}

/// What follows `BEGIN` on a line that starts with it.
fn begin(line: &[u8]) -> Option<&[u8]> {
    let t = line.trim_ascii_start();
    if t.len() >= 5 && t[..5].eq_ignore_ascii_case(b"BEGIN") {
        match t.get(5) {
            None => Some(b""),
            Some(b) if b.is_ascii_whitespace() => Some(&t[5..]),
            _ => None,
        }
    } else {
        None
    }
}

/// The partition a `BEGIN` line opens (`rest` is what follows `BEGIN`): the main bulk data
/// ([`MAIN`]) or superelement `n`.
fn partition(no: usize, rest: &[u8]) -> Result<i64, ParseError> {
    let rest = rest.trim_ascii();
    let rest = match rest {
        [b, u, l, k, tail @ ..]
            if [*b, *u, *l, *k].eq_ignore_ascii_case(b"BULK")
                && tail.first().is_none_or(|c| c.is_ascii_whitespace()) =>
        {
            tail.trim_ascii()
        }
        _ => rest,
    };
    let compact: Vec<u8> = rest
        .iter()
        .filter(|b| !b.is_ascii_whitespace())
        .map(|b| b.to_ascii_uppercase())
        .take(64)
        .collect();
    if compact.is_empty() {
        return Ok(MAIN);
    }
    if let Some(n) = compact.strip_prefix(b"SUPER=") {
        return match int(n) {
            Some(n) if n >= 0 => Ok(n),
            _ => Err(ParseError::line(
                no,
                format!(
                    "superelement id '{}' is not a non-negative integer",
                    String::from_utf8_lossy(n)
                ),
            )),
        };
    }
    Err(ParseError::line(
        no,
        format!(
            "partition 'BEGIN {}' is not read (only the main bulk data and BEGIN SUPER=n)",
            text::clip(&String::from_utf8_lossy(rest))
        ),
    ))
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

/// Parses Nastran bulk data; superelement partitions read apart are reported in `warnings`.
pub fn parse(bytes: &[u8], warnings: &mut Vec<String>) -> Result<Mesh, ParseError> {
    let bytes = text::decode(bytes)?;
    let bytes: &[u8] = &bytes;
    let first = bulk_start(bytes);
    let mut model = Model {
        part: MAIN,
        ..Model::default()
    };
    let mut card = Card {
        kind: Kind::Other,
        name: [0; 8],
        name_len: 0,
        large: false,
        line: 0,
        fields: [Field::EMPTY; FIELDS],
        filled: 0,
        open: false,
        replicated: None,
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
        if let Some(rest) = begin(raw) {
            model.finish_card(&card)?;
            card.open = false;
            model.part = partition(no, rest)?;
            if model.part != MAIN && model.parts_seen.insert(model.part) {
                model.parts.push((model.part, no));
            }
            continue;
        }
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
        if marker == Some(b'=') {
            // A replication line (`=`, `==`, `=(n)`): it repeats the card before it.
            if card.open && card.kind != Kind::Other {
                return Err(ParseError::line(
                    no,
                    format!(
                        "replication ('{}') of the {} card at line {} is not supported: write \
                         the replicated cards out",
                        text::clip(&String::from_utf8_lossy(head)),
                        card.name(),
                        card.line
                    ),
                ));
            }
            // It repeats a card we ignore: ignored with it.
            continue;
        }
        model.finish_card(&card)?;
        // A new card.
        card.filled = 0;
        card.replicated = None;
        let large = head.ends_with(b"*");
        let bare = head.strip_suffix(b"*").unwrap_or(head);
        let is = |word: &[u8]| bare.eq_ignore_ascii_case(word);
        let kind = if is(b"GRID") {
            Kind::Grid
        } else if is(b"CTRIA3") || is(b"CTRIAR") || is(b"CTRIA6") {
            Kind::Tria
        } else if is(b"CQUAD4") || is(b"CQUADR") || is(b"CQUAD8") {
            Kind::Quad
        } else if is(b"CORD2R") {
            Kind::Cord2(Sys::Rectangular)
        } else if is(b"CORD2C") {
            Kind::Cord2(Sys::Cylindrical)
        } else if is(b"CORD2S") {
            Kind::Cord2(Sys::Spherical)
        } else if is(b"CORD1R") {
            Kind::Cord1(Sys::Rectangular)
        } else if is(b"CORD1C") {
            Kind::Cord1(Sys::Cylindrical)
        } else if is(b"CORD1S") {
            Kind::Cord1(Sys::Spherical)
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
    model.convert_to_basic()?;
    if !model.parts.is_empty() {
        let named: Vec<String> = model
            .parts
            .iter()
            .take(8)
            .map(|(n, line)| format!("SUPER={n} at line {line}"))
            .collect();
        let more = model.parts.len().saturating_sub(named.len());
        warnings.push(format!(
            "read {} superelement partition(s) ({}{}) apart from the main bulk data: each has \
             its own GRID ids and is its own part of the mesh",
            model.parts.len(),
            named.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        ));
    }
    let Model {
        positions,
        ids,
        elements,
        ..
    } = model;
    let mut triangles = Vec::with_capacity(elements.len());
    for (g, line, part) in elements {
        let mut t = [0u32; 3];
        for k in 0..3 {
            t[k] = *ids.get(&(part, g[k])).ok_or_else(|| {
                ParseError::line(
                    line,
                    format!(
                        "element refers to GRID {} which is not defined{}",
                        g[k],
                        in_part(part)
                    ),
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
        let a = parse(small, &mut Vec::new()).unwrap();
        let b = parse(large, &mut Vec::new()).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.positions[0], [1.0, 0.2, 35.0]);
        assert_eq!(a.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn unknown_grid_names_the_element_line() {
        let s = b"GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\n$ c\nCTRIA3,5,1,1,2,3\n";
        let e = parse(s, &mut Vec::new()).unwrap_err();
        assert_eq!(e.at, Location::Line(4));
        assert!(e.message.contains("GRID 3 which is not defined"));
    }

    fn read(s: &str) -> Result<Mesh, ParseError> {
        parse(s.as_bytes(), &mut Vec::new())
    }

    #[test]
    fn large_field_cord2c_over_three_lines_and_a_rotated_axis() {
        // CORD2C 5: origin (0, 0, 1), z axis along basic x, xz plane through basic y: its x
        // axis is basic y, its y axis basic z. (R 2, theta 30, z 4) is x 4 + y (2 cos 30) +
        // z (1 + 2 sin 30) = (4, sqrt 3, 2).
        let large = format!(
            "{:<8}{:>16}{:>16}{:>16}{:>16}\n{:<8}{:>16}{:>16}{:>16}{:>16}\n{:<8}{:>16}{:>16}{:>16}\n\
             GRID,1,5,2.,30.,4.\nGRID,2,,0.,0.,0.\nGRID,3,,1.,0.,0.\nCTRIA3,1,1,1,2,3\n",
            "CORD2C*", 5, "", "0.", "0.", "*", "1.", "1.", "0.", "1.", "*", "0.", "1.", "1."
        );
        let m = read(&large).unwrap();
        let p = m.positions[0];
        let q = [4.0, 3f64.sqrt(), 2.0];
        assert!((0..3).all(|c| (p[c] - q[c]).abs() < 1e-12), "{p:?}");
    }

    #[test]
    fn system_errors_name_their_line() {
        let tri = "GRID,2,,0.,0.,0.\nGRID,3,,1.,0.,0.\nCTRIA3,1,1,1,2,3\n";
        // A CORD1 through a GRID given in the system itself.
        let e = read(&format!("CORD1R,4,1,2,3\nGRID,1,4,0.,0.,1.\n{tri}")).unwrap_err();
        assert_eq!(e.at, Location::Line(1));
        assert!(
            e.message
                .contains("CORD1R 4 is defined through itself (systems 4 -> 4)")
        );
        // Defined twice; in an undefined system; nested too deep.
        let c = |cid: i64, rid: i64| format!("CORD2R,{cid},{rid},0.,0.,0.,0.,0.,1.\n+,1.,0.,0.\n");
        let e = read(&format!("GRID,1,7,0.,0.,0.\n{}{}{tri}", c(7, 0), c(7, 0))).unwrap_err();
        assert_eq!(e.at, Location::Line(4));
        assert!(
            e.message
                .contains("system 7 is defined twice (first at line 2)")
        );
        let e = read(&format!("GRID,1,7,0.,0.,0.\n{}{tri}", c(7, 9))).unwrap_err();
        assert_eq!(e.at, Location::Line(2));
        assert!(e.message.contains("RID=9, which no"), "{}", e.message);
        let chain: String = (1..=300).map(|k| c(k, k - 1)).collect();
        let e = read(&format!("GRID,1,300,0.,0.,0.\n{chain}{tri}")).unwrap_err();
        assert!(
            e.message.contains("nested more than 256 deep"),
            "{}",
            e.message
        );
        // 200 deep is read: each system one further along z.
        let chain: String = (1..=200)
            .map(|k| format!("CORD2R,{k},{},0.,0.,1.,0.,0.,2.\n+,1.,0.,1.\n", k - 1))
            .collect();
        let m = read(&format!("GRID,1,200,0.,0.,0.\n{chain}{tri}")).unwrap();
        assert_eq!(m.positions[0], [0.0, 0.0, 200.0]);
    }

    #[test]
    fn fields_a_card_leaves_out_are_blank() {
        // GRID* without its continuation: X3 is blank (0.0), not the CTRIA3's G3 before it.
        let s = "GRID,2,,0.,1.,0.\nGRID,3,,1.,0.,0.\nCTRIA3,1,1,7,2,3\nGRID*,7,0,1.,2.\n";
        assert_eq!(read(s).unwrap().positions[2], [1.0, 2.0, 0.0]);
        // CORD2R* with only its first line, after a CORD2R that has all its points: B and C
        // are blank, the origin, not the first card's.
        let s = "CORD2R,1,,0.,0.,0.,0.,0.,1.\n+,1.,0.,0.\nCORD2R*,2,0,0.,0.\nGRID,1,2,1.,0.,0.\n\
                 GRID,2,,0.,0.,0.\nGRID,3,,1.,0.,0.\nCTRIA3,1,1,1,2,3\n";
        let e = read(s).unwrap_err();
        assert_eq!(e.at, Location::Line(3));
        assert!(e.message.contains("collinear"), "{}", e.message);
    }

    #[test]
    fn a_point_beyond_finite_numbers_is_an_error() {
        let s = "CORD2R,1,,1.7+308,0.,0.,1.7+308,0.,1.+300\n+,1.70001+308,0.,0.\n\
                 GRID,1,1,1.7+308,0.,0.\n\
                 GRID,2,,0.,0.,0.\nGRID,3,,1.,0.,0.\nCTRIA3,1,1,1,2,3\n";
        let e = read(s).unwrap_err();
        assert_eq!(e.at, Location::Line(3));
        assert!(
            e.message.contains("outside the range of finite numbers"),
            "{}",
            e.message
        );
    }

    #[test]
    fn replication_of_a_card_we_read_is_refused() {
        let s = "GRID,1,,0.,0.,0.\nGRID,2,,=,1.,0.\nGRID,3,,1.,0.,0.\nCTRIA3,1,1,1,2,3\n";
        let e = read(s).unwrap_err();
        assert_eq!(e.at, Location::Line(2));
        assert!(
            e.message.contains("GRID card: replication fields"),
            "{}",
            e.message
        );
        // Of a card we ignore: ignored with it.
        let s = "PSHELL,1,1,1.\n=(3)\nGRID,1,,0.,0.,0.\nGRID,2,,0.,1.,0.\nGRID,3,,1.,0.,0.\n\
                 CTRIA3,1,1,1,2,3\n";
        assert_eq!(read(s).unwrap().n_faces(), 1);
    }
}
