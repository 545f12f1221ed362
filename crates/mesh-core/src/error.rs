//! The error type of mesh-core.

use std::fmt;
use std::path::PathBuf;

/// Everything that can go wrong in mesh-core: reading files, validating meshes,
/// building operators and solving eigenproblems.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// A computation stopped at its run's time-out or interruption.
    #[error(transparent)]
    Stopped(#[from] crate::cancel::Stopped),
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file is not well formed.
    #[error("{path}:{line}: {reason}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number (0 when the format is binary or the line is unknown).
        line: usize,
        /// What was expected and what was found.
        reason: String,
    },
    /// The file's extension names no format this crate reads.
    #[error("{path}: unknown mesh format (expected .off, .obj or .ply)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// An output path cannot be written (checked before any work).
    #[error("{path}: {problem}")]
    BadOutput {
        /// The path as given.
        path: PathBuf,
        /// Why it cannot take the output.
        problem: OutputProblem,
    },
    /// A mesh read from a file failed validation.
    #[error("{path}: {source}")]
    InFile {
        /// The file.
        path: PathBuf,
        /// The validation error.
        source: Box<MeshError>,
    },
    /// The mesh has no vertices or no faces.
    #[error("the mesh has no {what}")]
    Empty {
        /// "vertices" or "faces".
        what: &'static str,
    },
    /// The mesh has fewer vertices than an operation needs.
    #[error("mesh too small: {vertices} vertices, {needed} needed for {purpose}")]
    TooSmall {
        /// The mesh's (or operator's) vertex count.
        vertices: usize,
        /// How many the operation needs.
        needed: usize,
        /// The operation ("the eigenpairs requested", "the Krylov basis").
        purpose: &'static str,
    },
    /// More vertices than a `u32` index addresses.
    #[error("{vertices} vertices exceed the u32 index range")]
    TooManyVertices {
        /// The vertex count.
        vertices: usize,
    },
    /// At least half the edges have zero length, so a kernel width relative
    /// to the median edge does not exist.
    #[error("the median edge length is zero")]
    ZeroMedianEdge,
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinite {
        /// The vertex.
        vertex: usize,
    },
    /// A face references a vertex that does not exist.
    #[error("face {face} references vertex {index}, but the mesh has {vertices} vertices")]
    IndexOutOfRange {
        /// The face.
        face: usize,
        /// The offending index.
        index: u64,
        /// Number of vertices.
        vertices: usize,
    },
    /// A face uses the same vertex twice.
    #[error("face {face} repeats vertex {vertex}")]
    RepeatedVertex {
        /// The face.
        face: usize,
        /// The repeated vertex.
        vertex: u32,
    },
    /// A face has zero area where an operator needs a positive one.
    #[error("face {face} is degenerate (zero area)")]
    DegenerateMesh {
        /// The face.
        face: usize,
    },
    /// A vertex belongs to no face, so it has no mass.
    #[error("vertex {vertex} belongs to no face")]
    IsolatedVertex {
        /// The vertex.
        vertex: usize,
    },
    /// A parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The field name.
        name: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// A sparse factorization failed (matrix not positive definite, or out of memory).
    #[error("factorization failed: {reason}")]
    Factorization {
        /// What the solver reported.
        reason: String,
    },
    /// An iterative solver stopped before reaching its tolerance.
    #[error("not converged after {iterations} iterations (largest residual {residual:e})")]
    NotConverged {
        /// Iterations or restarts used.
        iterations: usize,
        /// Largest residual reached.
        residual: f64,
    },
    /// No mirror plane maps enough vertices to an exact twin for an
    /// extrinsic symmetry map.
    #[error(
        "shape is not mirror-symmetric: the best plane (axis {axis}) maps {:.1}% of the vertices to an exact twin, below {:.1}%",
        100.0 * twins, 100.0 * needed
    )]
    NotSymmetric {
        /// The best plane's axis (0, 1 or 2).
        axis: usize,
        /// The fraction of vertices in 2-cycles or fixed points.
        twins: f64,
        /// The fraction needed.
        needed: f64,
    },
    /// Pairing each vertex with the nearest to its mirror image is not an
    /// involution within the tolerance (the positions are not nearly
    /// symmetric).
    #[error(
        "vertex {vertex}'s mirror image is {gap:.3e} from its nearest vertex {nearest}, which is not its twin"
    )]
    NoMirrorTwin {
        /// The vertex.
        vertex: usize,
        /// The vertex nearest to its mirror image.
        nearest: usize,
        /// The distance between the two.
        gap: f64,
    },
    /// Two objects that must agree in size do not.
    #[error("size mismatch: {found} {what} for {expected}")]
    SizeMismatch {
        /// What is counted ("positions", "output rows").
        what: &'static str,
        /// How many there are.
        found: usize,
        /// How many there must be.
        expected: usize,
    },
    /// Two matrices that must share a sparsity pattern do not.
    #[error("{what} needs two matrices of one sparsity pattern")]
    PatternMismatch {
        /// The operation.
        what: &'static str,
    },
}

/// Shorthand for results in this crate.
pub type Result<T, E = MeshError> = std::result::Result<T, E>;

impl MeshError {
    /// Attach a file path to a validation error.
    pub fn in_file(self, path: impl Into<PathBuf>) -> Self {
        match self {
            e @ (MeshError::Io { .. }
            | MeshError::Parse { .. }
            | MeshError::UnknownFormat { .. }
            | MeshError::BadOutput { .. }
            | MeshError::InFile { .. }) => e,
            other => MeshError::InFile {
                path: path.into(),
                source: Box::new(other),
            },
        }
    }
}

/// Why a path cannot take an output.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum OutputProblem {
    /// The path is a directory.
    IsDirectory,
    /// The path is not a directory where one is written (a sweep's records).
    NotDirectory,
    /// The directory that would hold the file does not exist.
    MissingDirectory(PathBuf),
    /// What would hold the file is not a directory.
    ParentNotDirectory(PathBuf),
    /// Symbolic links loop or chain too long.
    LinkLoop,
}

impl fmt::Display for OutputProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OutputProblem::IsDirectory => write!(f, "is a directory, expected a file"),
            OutputProblem::NotDirectory => {
                write!(
                    f,
                    "exists and is not a directory (results go into a directory)"
                )
            }
            OutputProblem::MissingDirectory(dir) => {
                write!(f, "directory {} does not exist", dir.display())
            }
            OutputProblem::ParentNotDirectory(dir) => {
                write!(f, "{} is not a directory", dir.display())
            }
            OutputProblem::LinkLoop => write!(f, "too many levels of symbolic links"),
        }
    }
}
