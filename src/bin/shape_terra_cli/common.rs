//! What every subcommand shares: the error type, output destinations, the guard against
//! overwriting the input, and reading with the global options.

use shape_terra::Mesh;
use shape_terra::index::{self, FileError};
use shape_terra::io::ReadError;
use shape_terra::mesh::MeshError;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Why a command failed. Every variant's message is one line that names the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The mesh could not be read or analysed, or a stage failed on it: the one line the
    /// library gives (`index::FileError`), the same that `batch` records for a failed part.
    #[error(transparent)]
    File(#[from] FileError),
    /// A command-line value is out of range.
    #[error("invalid parameter: {0}")]
    Params(String),
    /// The region file could not be read or holds something other than vertex indices.
    #[error("{}: {message}", path.display())]
    Region {
        /// The region file.
        path: PathBuf,
        /// What is wrong, with the line.
        message: String,
    },
    /// An output path names the input mesh.
    #[error("{}: refusing to overwrite the input mesh; choose another output file", path.display())]
    Overwrite {
        /// The output path given.
        path: PathBuf,
    },
    /// The feature index could not be opened, read or written, or an input path of `batch`
    /// is unusable (missing, an unreadable folder, a bad pattern): the library's own error.
    #[error(transparent)]
    Index(#[from] index::Error),
    /// An output could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The output path (`-` for standard output).
        path: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
}

impl CliError {
    /// A failure of the library's pipeline on the mesh in `path`, as one line naming it.
    pub fn from_pipeline(path: &Path, e: shape_terra::Error) -> Self {
        CliError::File(FileError::from_pipeline(path, e))
    }

    /// A failure of `stage` on the mesh in `path`.
    pub fn stage(path: &Path, stage: &'static str, message: impl ToString) -> Self {
        CliError::File(FileError::stage(path, stage, message))
    }

    /// The mesh in `path` cannot be analysed.
    pub fn invalid_mesh(path: &Path, source: MeshError) -> Self {
        CliError::File(FileError::InvalidMesh {
            path: path.to_path_buf(),
            source,
        })
    }
}

impl From<ReadError> for CliError {
    fn from(e: ReadError) -> Self {
        CliError::File(FileError::Read(e))
    }
}

/// A database error naming the file.
pub fn db_error(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::Index(index::Error::Db {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// An unusable input path, naming it.
pub fn input_error(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::Index(index::Error::Input {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Whether `path` means standard output.
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Refuses an output path that names the input file (same canonical path, or on Unix the same
/// device and inode, which also catches hard links). An output that does not exist yet is
/// compared through its canonical parent directory.
pub fn refuse_overwrite(input: &Path, output: &Path) -> Result<(), CliError> {
    if is_stdout(output) {
        return Ok(());
    }
    let Ok(input_canon) = input.canonicalize() else {
        return Ok(()); // the reader reports an unreadable input
    };
    let output_canon = match output.canonicalize() {
        Ok(p) => Some(p),
        Err(_) => {
            let parent = match output.parent() {
                Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                _ => PathBuf::from("."),
            };
            match (parent.canonicalize(), output.file_name()) {
                (Ok(p), Some(name)) => Some(p.join(name)),
                _ => None,
            }
        }
    };
    if output_canon.as_deref() == Some(input_canon.as_path()) || same_inode(input, output) {
        return Err(CliError::Overwrite {
            path: output.to_path_buf(),
        });
    }
    Ok(())
}

#[cfg(unix)]
fn same_inode(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_inode(_: &Path, _: &Path) -> bool {
    false
}

/// Writes what `body` produces to `path` (or standard output for `-`), buffered, and maps any
/// failure to [`CliError::Write`]. A closed standard output (a pipe into `head`) is not an
/// error.
pub fn write_output(
    path: &Path,
    body: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), CliError> {
    let result = if is_stdout(path) {
        let stdout = io::stdout();
        let mut w = BufWriter::new(stdout.lock());
        body(&mut w).and_then(|_| w.flush())
    } else {
        File::create(path).and_then(|f| {
            let mut w = BufWriter::new(f);
            body(&mut w)?;
            w.flush()
        })
    };
    match result {
        Err(e) if is_stdout(path) && e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
        Err(source) => Err(CliError::Write {
            path: path.to_path_buf(),
            source,
        }),
        Ok(()) => Ok(()),
    }
}

/// Prints `text` on standard output, ignoring a closed pipe.
pub fn print_stdout(text: &str) -> Result<(), CliError> {
    write_output(Path::new("-"), |w| w.write_all(text.as_bytes()))
}

/// The read options of every command (the global `--weld`).
pub fn read_options() -> shape_terra::io::ReadOptions {
    let mut options = shape_terra::io::ReadOptions::default();
    options.weld_tolerance = WELD.get().copied().flatten();
    options
}

/// Reads the mesh in `path` (any supported format).
pub fn read(path: &Path) -> Result<Mesh, CliError> {
    Ok(shape_terra::io::read_mesh_with(path, &read_options())?)
}

/// [`read`], with what the reader skipped or assumed (its warnings).
pub fn read_warned(path: &Path) -> Result<shape_terra::io::MeshRead, CliError> {
    Ok(shape_terra::io::read_mesh_warned(path, &read_options())?)
}

/// The global `--weld` tolerance, set once by `main` before any command runs.
pub static WELD: std::sync::OnceLock<Option<f64>> = std::sync::OnceLock::new();

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overwrite_is_refused_through_links_and_other_spellings() {
        let dir =
            std::env::temp_dir().join(format!("shape-terra-overwrite-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let input = dir.join("part.obj");
        std::fs::write(&input, "v 0 0 0\n").unwrap();
        let refused = |out: &Path| {
            matches!(
                refuse_overwrite(&input, out),
                Err(CliError::Overwrite { .. })
            )
        };
        assert!(refused(&input));
        assert!(refused(&dir.join("sub").join("..").join("part.obj")));
        #[cfg(unix)]
        {
            std::fs::hard_link(&input, dir.join("hard.obj")).unwrap();
            std::os::unix::fs::symlink(&input, dir.join("soft.obj")).unwrap();
            assert!(refused(&dir.join("hard.obj")));
            assert!(refused(&dir.join("soft.obj")));
        }
        assert!(!refused(&dir.join("part.ply")));
        assert!(!refused(&dir.join("sub").join("part.obj")));
        assert!(!refused(Path::new("-")));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
