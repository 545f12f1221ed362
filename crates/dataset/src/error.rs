//! Errors of the dataset crate.

use mesh_core::MeshError;
use std::path::PathBuf;

/// What can go wrong reading, checking or generating a dataset.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// A mesh or label file could not be read or is malformed.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A file the dataset needs is absent.
    #[error("{file}: missing ({reason})")]
    Missing {
        /// The expected file.
        file: PathBuf,
        /// What needed it.
        reason: String,
    },
    /// A file is present but cannot be used (its header, its labels...).
    #[error("{file}: {reason}")]
    Unusable {
        /// The file.
        file: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// Two files disagree (a label file and its mesh, say).
    #[error("{file}: {reason}")]
    Mismatch {
        /// The file found at fault.
        file: PathBuf,
        /// How it disagrees.
        reason: String,
    },
    /// A null shape a transformation cannot start from.
    #[error("{name}: unusable null shape: {reason}")]
    BadNull {
        /// The null (file name or description).
        name: String,
        /// Why.
        reason: String,
    },
    /// A parameter out of its range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A transformation could not be carried out on this shape.
    #[error("{what}: {reason}")]
    Transform {
        /// The class and strength.
        what: String,
        /// Why.
        reason: String,
    },
}

/// Result with [`DatasetError`].
pub type Result<T> = std::result::Result<T, DatasetError>;
