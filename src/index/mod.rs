//! The feature index of many parts (`shared/spec/index-v1.md`): which files a batch takes
//! ([`inputs`]), how one part becomes a row ([`part`]), and the SQLite database the rows go to
//! ([`db`]).
//!
//! Why in the library and not only in the command line: `shape-terra batch` and the Python
//! package's Dask batch (`shape_terra.dask`, through the C ABI's `st_inputs_*`, `st_part_*` and
//! `st_index_*`) must select the same files, record the same report or error for each and
//! write the same rows; with one implementation they cannot drift apart.

pub mod db;
pub mod inputs;
pub mod part;

pub use db::{Outcome, PartRow, insert_part, is_indexed, open_read, open_write};
pub use inputs::{Input, MESH_EXTENSIONS, for_each_input, sha256_file};
pub use part::{FileError, recognize_part};

use std::path::PathBuf;

/// Why the index or an input list could not be used. Each message is one line naming the file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The database could not be opened, read or written, or is not an index-v1 database.
    #[error("{}: {message}", path.display())]
    Db {
        /// The database file.
        path: PathBuf,
        /// SQLite's message, or what is wrong with the file.
        message: String,
    },
    /// An input path is unusable (missing, an unreadable folder, a bad pattern).
    #[error("{}: {message}", path.display())]
    Input {
        /// The path given.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}
