//! The report's errors.

use benchmark::BenchError;
use dataset::DatasetError;
use mesh_core::MeshError;
use std::path::PathBuf;

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Reading records, maps or the tables.
    #[error(transparent)]
    Bench(#[from] BenchError),
    /// Reading a mesh or writing a file.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// The dataset the records name.
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    /// A results directory that is not a sweep's.
    #[error("{path}: {reason}")]
    Results {
        /// The directory.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A curve could not be drawn.
    #[error("a curve could not be drawn: {0}")]
    Plot(String),
}

/// The report's result type.
pub type Result<T> = std::result::Result<T, ReportError>;
