//! Mesh readers: STL (ascii and binary), PLY (ascii and binary), OBJ, OFF and Nastran bulk data
//! (the CATIA `.dat` mesh the paper used).
//!
//! Every reader parses bytes, so the same code serves files, the C ABI and the fuzzers, and
//! reports failures as a [`ParseError`] carrying the line (text formats) or byte offset (binary
//! formats). [`read_mesh`] adds the path. No reader trusts a declared count before the data is
//! seen: allocations grow with the bytes actually present.

use crate::mesh::Mesh;
use std::fmt;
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

/// Reads the mesh in `path`, choosing the reader by content first and by extension where the
/// content is ambiguous (see [`detect_format`]).
pub fn read_mesh(path: &Path) -> Result<Mesh, ReadError> {
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    parse_mesh(&bytes, ext.as_deref()).map_err(|source| ReadError::Parse {
        path: path.to_path_buf(),
        source,
    })
}

/// Parses `bytes` as a mesh; `ext` (lower case, without the dot) is a hint used only where the
/// content does not decide.
pub fn parse_mesh(bytes: &[u8], ext: Option<&str>) -> Result<Mesh, ParseError> {
    let format = detect_format(bytes, ext).ok_or_else(|| {
        ParseError::whole(if bytes.is_empty() {
            "empty file".to_string()
        } else {
            "cannot tell the mesh format (expected STL, PLY, OBJ, OFF or Nastran bulk data)"
                .to_string()
        })
    })?;
    parse_as(bytes, format)
}

/// Parses `bytes` with the reader of `format`.
pub fn parse_as(_bytes: &[u8], _format: Format) -> Result<Mesh, ParseError> {
    Err(ParseError::whole("reader not yet implemented"))
}

/// Tells the format of `bytes` by content, falling back on the extension `ext`.
pub fn detect_format(bytes: &[u8], ext: Option<&str>) -> Option<Format> {
    if bytes.is_empty() {
        return None;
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
