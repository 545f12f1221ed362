//! Why a method could not produce a correspondence.

use crate::error::MeshError;

/// Why a method could not produce a correspondence.
#[derive(Debug, thiserror::Error)]
pub enum MatchError {
    /// A mesh operation failed (bad mesh, solver did not converge...).
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A method parameter is invalid.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The field.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// The method ran but its output is unusable.
    #[error("invalid correspondence: {reason}")]
    InvalidOutput {
        /// What is wrong.
        reason: String,
    },
    /// The method failed for a reason of its own.
    #[error("{reason}")]
    Failed {
        /// What happened.
        reason: String,
    },
    /// The method gave up, or was stopped, at its time limit.
    #[error("no answer within {seconds:.1} s")]
    TimedOut {
        /// The limit.
        seconds: f64,
    },
    /// An error of the method's own type (for example an external program's).
    #[error(transparent)]
    Method(Box<dyn std::error::Error + Send + Sync>),
    /// A per-shape computation failed: which shape (its role and file when
    /// the caller said, see [`Shape::with_origin`](super::Shape::with_origin)), and why.
    #[error("{shape}: {source}")]
    InShape {
        /// The shape, as [`Shape::origin`](super::Shape::origin) names it.
        shape: String,
        /// What failed.
        source: Box<MatchError>,
    },
}

impl MatchError {
    /// A method's parameter `name` refused for `reason`: what every
    /// `params.rs`'s `validate` returns for its first bad field.
    pub fn invalid_parameter<T>(name: &'static str, reason: String) -> Result<T, MatchError> {
        Err(MatchError::InvalidParameter { name, reason })
    }
}
