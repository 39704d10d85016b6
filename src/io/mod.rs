//! Mesh readers: STL (ascii and binary), PLY (ascii and binary), OBJ, OFF and Nastran bulk data
//! (the CATIA `.dat` mesh the paper used), and the PLY writer of meshes with per-vertex
//! results ([`write_ply`]: retention, feature colours) for MeshLab.
//!
//! Every reader parses bytes, so the same code serves files, the C ABI and the fuzzers, and
//! reports failures as a [`ParseError`] carrying the line (text formats) or byte offset (binary
//! formats). [`read_mesh`] adds the path. No reader trusts a declared count before the data is
//! seen: allocations grow with the bytes actually present.
//!
//! What a reader skipped or assumed without refusing the file (statements it does not use, an
//! unknown PLY header line, superelement partitions read apart) comes back as warnings from
//! [`read_mesh_warned`] and [`parse_mesh_warned`], which the pipeline puts into the report's
//! `warnings`; [`read_mesh`] and [`parse_mesh`] drop them.

use crate::mesh::Mesh;
use crate::mesh::weld::weld_tolerance;
use std::fmt;

mod nastran;
mod obj;
mod off;
mod ply;
mod ply_write;
mod stl;
mod text;

pub use ply_write::{Property as PlyProperty, write as write_ply};

use std::path::{Path, PathBuf};

/// Where in the input a parse failure is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// 1-based line of a text format.
    Line(usize),
    /// 0-based byte offset of a binary format.
    Byte(u64),
    /// The input as a whole (for instance an empty file).
    Whole,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::Whole => Ok(()),
        }
    }
}

/// The mesh file formats this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// STL, ascii or binary (told apart by content).
    Stl,
    /// PLY, ascii or binary.
    Ply,
    /// Wavefront OBJ.
    Obj,
    /// Object File Format.
    Off,
    /// Nastran bulk data (CATIA `.dat`, `.nas`, `.bdf`).
    Nastran,
}

/// A failure to parse bytes as a mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError {
    /// Where it failed.
    pub at: Location,
    /// What is wrong, in words a user can act on.
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.at {
            Location::Whole => write!(f, "{}", self.message),
            at => write!(f, "{at}: {}", self.message),
        }
    }
}

impl std::error::Error for ParseError {}

impl ParseError {
    /// A failure at 1-based `line` of a text format.
    pub fn line(line: usize, message: impl Into<String>) -> Self {
        Self {
            at: Location::Line(line),
            message: message.into(),
        }
    }
    /// A failure at 0-based byte `offset` of a binary format.
    pub fn byte(offset: u64, message: impl Into<String>) -> Self {
        Self {
            at: Location::Byte(offset),
            message: message.into(),
        }
    }
    /// A failure of the input as a whole.
    pub fn whole(message: impl Into<String>) -> Self {
        Self {
            at: Location::Whole,
            message: message.into(),
        }
    }
}

/// A failure to read a mesh file.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file was read but its content is not a valid mesh of its format.
    #[error("{}: {source}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What failed, and where.
        #[source]
        source: ParseError,
    },
}

/// A mesh as read, with what the reader skipped or assumed (one sentence each, naming the
/// line or byte; [`read_mesh_warned`] puts the path in front).
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct MeshRead {
    /// The mesh.
    pub mesh: Mesh,
    /// What the reader skipped or assumed; empty when nothing.
    pub warnings: Vec<String>,
}

/// How a mesh is read.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Merge vertices closer than this distance (mesh units) after reading, for triangle soups
    /// written with rounding. Default `None`: only STL is welded, by exact coordinate equality
    /// (report-v1); indexed formats keep their own vertices. When set, it applies to every
    /// format, after the exact weld of STL; must be positive and finite.
    pub weld_tolerance: Option<f64>,
}

impl ReadOptions {
    /// Options that weld within `tol` mesh units.
    pub fn with_weld_tolerance(tol: f64) -> Self {
        Self {
            weld_tolerance: Some(tol),
        }
    }
}

/// Reads the mesh in `path`, choosing the reader by content first and by extension where the
/// content is ambiguous (see [`detect_format`]).
pub fn read_mesh(path: &Path) -> Result<Mesh, ReadError> {
    read_mesh_with(path, &ReadOptions::default())
}

/// [`read_mesh`] with options.
pub fn read_mesh_with(path: &Path, options: &ReadOptions) -> Result<Mesh, ReadError> {
    read_mesh_warned(path, options).map(|r| r.mesh)
}

/// [`read_mesh_with`], also returning the reader's warnings, each starting with the path.
pub fn read_mesh_warned(path: &Path, options: &ReadOptions) -> Result<MeshRead, ReadError> {
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let mut read =
        parse_mesh_warned(&bytes, ext.as_deref(), options).map_err(|source| ReadError::Parse {
            path: path.to_path_buf(),
            source,
        })?;
    for w in &mut read.warnings {
        *w = format!("{}: {w}", path.display());
    }
    Ok(read)
}

/// Parses `bytes` as a mesh; `ext` (lower case, without the dot) is a hint used only where the
/// content does not decide.
pub fn parse_mesh(bytes: &[u8], ext: Option<&str>) -> Result<Mesh, ParseError> {
    parse_mesh_with(bytes, ext, &ReadOptions::default())
}

/// [`parse_mesh`] with options.
pub fn parse_mesh_with(
    bytes: &[u8],
    ext: Option<&str>,
    options: &ReadOptions,
) -> Result<Mesh, ParseError> {
    parse_mesh_warned(bytes, ext, options).map(|r| r.mesh)
}

/// [`parse_mesh_with`], also returning the reader's warnings.
pub fn parse_mesh_warned(
    bytes: &[u8],
    ext: Option<&str>,
    options: &ReadOptions,
) -> Result<MeshRead, ParseError> {
    let format = detect_format(bytes, ext).ok_or_else(|| {
        ParseError::whole(if bytes.is_empty() {
            "empty file".to_string()
        } else {
            "cannot tell the mesh format (expected STL, PLY, OBJ, OFF or Nastran bulk data)"
                .to_string()
        })
    })?;
    let mut read = parse_as_warned(bytes, format)?;
    match options.weld_tolerance {
        None => {}
        Some(tol) if tol > 0.0 && tol.is_finite() => read.mesh = weld_tolerance(&read.mesh, tol).0,
        Some(tol) => {
            return Err(ParseError::whole(format!(
                "weld tolerance must be positive and finite, got {tol}"
            )));
        }
    }
    Ok(read)
}

/// Parses `bytes` with the reader of `format`. A file without any triangle is refused: it
/// may be valid in its format (a point cloud) but there is nothing to analyse.
pub fn parse_as(bytes: &[u8], format: Format) -> Result<Mesh, ParseError> {
    parse_as_warned(bytes, format).map(|r| r.mesh)
}

/// [`parse_as`], also returning the reader's warnings.
pub fn parse_as_warned(bytes: &[u8], format: Format) -> Result<MeshRead, ParseError> {
    if bytes.is_empty() {
        return Err(ParseError::whole("empty file"));
    }
    let mut warnings = Vec::new();
    let mesh = match format {
        Format::Stl => stl::parse(bytes),
        Format::Ply => ply::parse(bytes, &mut warnings),
        Format::Obj => obj::parse(bytes, &mut warnings),
        Format::Off => off::parse(bytes),
        Format::Nastran => nastran::parse(bytes, &mut warnings),
    }?;
    if mesh.triangles.is_empty() {
        return Err(ParseError::whole(format!(
            "no triangles in this {} file ({} vertices)",
            format.name(),
            mesh.positions.len()
        )));
    }
    Ok(MeshRead { mesh, warnings })
}

impl Format {
    /// The format's usual name, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Format::Stl => "STL",
            Format::Ply => "PLY",
            Format::Obj => "OBJ",
            Format::Off => "OFF",
            Format::Nastran => "Nastran bulk data",
        }
    }
}

/// How far into a file content detection looks, in bytes.
const SNIFF: usize = 64 * 1024;

/// Tells the format of `bytes` by content, falling back on the extension `ext` (lower case,
/// without the dot).
///
/// Decisive content first: the PLY magic line, the binary STL size rule
/// (`84 + 50 n == len`), an ascii STL (`solid` then `facet`/`endsolid`), an OFF header. Then
/// weaker content: a first statement of OBJ (`v`, `f`, `vn`, `o`, `g`, ...), or a line
/// starting a Nastran card (GRID, CTRIA3, CQUAD4, BEGIN BULK, ...) in the first 64 KiB. The
/// extension decides only what content does not (a truncated binary STL, a damaged header),
/// so the reader then reports what is wrong; `.dat`, `.nas` and `.bdf` fall back on Nastran.
pub fn detect_format(bytes: &[u8], ext: Option<&str>) -> Option<Format> {
    if bytes.is_empty() {
        return None;
    }
    let head = &bytes[..bytes.len().min(SNIFF)];
    if head.starts_with(b"ply\n") || head.starts_with(b"ply\r\n") {
        return Some(Format::Ply);
    }
    if stl::is_binary_by_size(bytes) || stl::looks_ascii(head) {
        return Some(Format::Stl);
    }
    // Text written as UTF-16 (with its byte-order mark) is told by its decoded content.
    let decoded = text::decode(head);
    let head: &[u8] = match &decoded {
        Ok(text) => text,
        Err(_) => head,
    };
    // The first statement that is not a comment.
    let first_word = text::Lines::new(head)
        .map(|(_, l)| text::strip_comment(l, b'#'))
        .find(|l| !l.trim_ascii().is_empty())
        .and_then(|l| l.split(|b| b.is_ascii_whitespace()).find(|w| !w.is_empty()))
        .and_then(|w| std::str::from_utf8(w).ok());
    if first_word.is_some_and(off::is_header) {
        return Some(Format::Off);
    }
    if matches!(
        first_word,
        Some("v" | "vt" | "vn" | "f" | "o" | "g" | "s" | "mtllib" | "usemtl")
    ) {
        return Some(Format::Obj);
    }
    if text::Lines::new(head).any(|(_, l)| nastran::looks_like_card(l)) {
        return Some(Format::Nastran);
    }
    match ext {
        Some("stl") => Some(Format::Stl),
        Some("ply") => Some(Format::Ply),
        Some("obj") => Some(Format::Obj),
        Some("off") => Some(Format::Off),
        Some("dat" | "nas" | "bdf") => Some(Format::Nastran),
        _ => None,
    }
}
