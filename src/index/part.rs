//! One part of a batch: its file recognized into a row of the index, the report or the one-line
//! error, never a panic.

use super::db::{Outcome, PartRow};
use super::inputs::Input;
use crate::io::{ReadError, ReadOptions};
use crate::mesh::MeshError;
use crate::pipeline::{self, Params};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A failure of the pipeline on one file, as the one line that names it: what `shape-terra
/// recognize` prints and what the index records for a part that failed.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The mesh could not be read; the message names the file and the line or byte.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The mesh was read but cannot be analysed.
    #[error("{}: invalid mesh: {source}", path.display())]
    InvalidMesh {
        /// The mesh file.
        path: PathBuf,
        /// What is wrong with it.
        source: MeshError,
    },
    /// A parameter is out of range.
    #[error("invalid parameter: {0}")]
    Params(String),
    /// A numerical stage failed on this mesh.
    #[error("{}: {stage}: {message}", path.display())]
    Stage {
        /// The mesh file.
        path: PathBuf,
        /// The stage ("laplacian", "refinement", "eigen", "heat", "recognize").
        stage: &'static str,
        /// What the stage reported.
        message: String,
    },
}

impl FileError {
    /// The pipeline's error `e` on the mesh in `path`.
    pub fn from_pipeline(path: &Path, e: pipeline::Error) -> Self {
        use pipeline::Error;
        match e {
            Error::Read(e) => FileError::Read(e),
            Error::Mesh(source) => FileError::InvalidMesh {
                path: path.to_path_buf(),
                source,
            },
            Error::InvalidParams(m) => FileError::Params(m),
            Error::Operator(e) => FileError::stage(path, "laplacian", e),
            Error::Remesh(e) => FileError::stage(path, "refinement", e),
            Error::Spectrum(e) => FileError::stage(path, "eigen", e),
            Error::Heat(e) => FileError::stage(path, "heat", e),
            other => FileError::stage(path, "recognize", other),
        }
    }

    /// A failure of `stage` on the mesh in `path`.
    pub fn stage(path: &Path, stage: &'static str, message: impl ToString) -> Self {
        FileError::Stage {
            path: path.to_path_buf(),
            stage,
            message: message.to_string(),
        }
    }
}

/// Recognizes `input` into its row: the report (its `input.path` set to the path the index
/// records) or the one-line error; a panic inside recognition is caught and recorded as the
/// part's internal error. `sha256` is the file's, computed by the caller (who asked the index
/// whether it is there first).
pub fn recognize_part(
    input: &Input,
    sha256: String,
    params: &Params,
    options: &ReadOptions,
) -> PartRow {
    let t = Instant::now();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        pipeline::read_and_recognize(&input.file, options, params, &mut pipeline::Silent)
    }));
    let seconds = t.elapsed().as_secs_f64();
    let outcome = match result {
        Ok(Ok((_, recognized))) => {
            let mut report = recognized.report;
            report.input.path = input.shown.clone();
            Outcome::Ok(Box::new(report))
        }
        Ok(Err(e)) => Outcome::Error(
            FileError::from_pipeline(&input.file, e)
                .to_string()
                .replace(['\n', '\r'], " "),
        ),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Outcome::Error(format!(
                "{}: internal error: {}",
                input.file.display(),
                msg.replace(['\n', '\r'], " ")
            ))
        }
    };
    PartRow {
        path: input.shown.clone(),
        sha256,
        seconds,
        outcome,
    }
}
