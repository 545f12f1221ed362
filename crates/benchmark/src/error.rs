//! Errors of the evaluation.

use mesh_core::MeshError;
use std::path::PathBuf;

/// What can go wrong evaluating a correspondence.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A mesh, label or geodesic operation failed.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A dataset could not be read.
    #[error(transparent)]
    Dataset(#[from] dataset::DatasetError),
    /// A correspondence file is malformed.
    #[error("{path}:{line}: {reason}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The line (1-based).
        line: usize,
        /// What was expected.
        reason: String,
    },
    /// A correspondence that does not fit its shapes, or other bad input.
    #[error("{0}")]
    Invalid(String),
    /// A shard that is not `I/N` with `1 <= I <= N`.
    #[error("shard `{given}`: {reason}")]
    InvalidShard {
        /// What was given.
        given: String,
        /// What was expected.
        reason: String,
    },
    /// Two result directories recorded one run with different results.
    #[error(
        "{method} on {pair} is recorded in {} and in {} with different results; merge only one of them",
        first.display(),
        second.display()
    )]
    RecordConflict {
        /// The method.
        method: String,
        /// The pair.
        pair: String,
        /// The directory of the first record.
        first: PathBuf,
        /// The directory of the other.
        second: PathBuf,
    },
    /// `--resume` found records made under other settings.
    #[error(
        "{}: {runs} recorded runs were made under other settings ({method} on {pair}: {difference}); resume with --force to run them again, or sweep into another directory",
        dir.display()
    )]
    ResumeMismatch {
        /// The output directory.
        dir: PathBuf,
        /// How many recorded runs differ.
        runs: usize,
        /// The first such run's method.
        method: String,
        /// Its pair.
        pair: String,
        /// What differs.
        difference: String,
    },
    /// Another sweep holds the output directory.
    #[error(
        "{}: another sweep is writing here ({holder}); wait for it to end, or remove {} if that process is gone",
        dir.display(),
        lock.display()
    )]
    Locked {
        /// The output directory.
        dir: PathBuf,
        /// The lock file.
        lock: PathBuf,
        /// Who holds it: pid, host, shard.
        holder: String,
    },
}

/// Result with [`BenchError`].
pub type Result<T> = std::result::Result<T, BenchError>;
