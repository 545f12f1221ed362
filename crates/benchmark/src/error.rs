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
    /// A correspondence that does not fit its shapes.
    #[error(transparent)]
    Correspondence(#[from] mesh_core::MatchError),
    /// Two inputs of one evaluation disagree in size.
    #[error("{what}: {have} entries for a shape of {expected} vertices")]
    SizeMismatch {
        /// What was given ("labels", "the symmetry map").
        what: &'static str,
        /// Its length.
        have: usize,
        /// The vertex count it should have.
        expected: usize,
    },
    /// An index beyond the shape it refers to.
    #[error("{what} {index} out of range ({len} vertices)")]
    OutOfRange {
        /// What holds the index ("label", "symmetry map entry").
        what: &'static str,
        /// The index.
        index: u64,
        /// The number of vertices.
        len: usize,
    },
    /// A matched point has no path to its ground truth.
    #[error("a matched point is unreachable from its ground truth (the null is disconnected)")]
    Unreachable,
    /// Nothing was given to score.
    #[error("nothing to score: {what}")]
    Empty {
        /// What is empty.
        what: &'static str,
    },
    /// A worker thread panicked; the results it held are lost.
    #[error("a worker thread panicked during {during}")]
    Panicked {
        /// What it was doing.
        during: &'static str,
    },
    /// A distance field the evaluation planned for was not computed (a bug).
    #[error("no distance field from vertex {vertex}")]
    MissingField {
        /// The source vertex.
        vertex: u32,
    },
    /// An invariant of the evaluation broke: a bug, reported rather than
    /// panicked on.
    #[error("internal error of the evaluation: {what}")]
    Internal {
        /// What broke.
        what: &'static str,
    },
    /// A result could not be written as JSON.
    #[error("{}: cannot be written as JSON: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// Why.
        source: serde_json::Error,
    },
    /// A run of the real-pair scoring failed.
    #[error("{method} on {pair}: {message}")]
    RunFailed {
        /// The method.
        method: String,
        /// The pair.
        pair: String,
        /// What its record says.
        message: String,
    },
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
    /// A run's file named from a method or pair name that cannot name one
    /// (read from a results directory, or given).
    #[error("{}: {source}", dir.display())]
    BadRunFile {
        /// The results directory.
        dir: PathBuf,
        /// What is wrong with the name.
        source: crate::names::RunFileError,
    },
    /// `runner score` into a directory whose records of that method were
    /// made otherwise (by a sweep, or from other maps).
    #[error(
        "{}: holds records of `{method}` made by {made_by}; score into another directory, or give --force to replace them",
        dir.display()
    )]
    ScoreOverRecords {
        /// The output directory.
        dir: PathBuf,
        /// The method's name.
        method: String,
        /// What made the records there.
        made_by: String,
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
