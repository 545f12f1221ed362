//! Why a method could not produce a correspondence.

use super::{OutputDefect, PointProblem};
use crate::error::MeshError;

/// Why a method could not produce a correspondence.
#[derive(Debug, thiserror::Error)]
pub enum MatchError {
    /// The run stopped at its time-out or interruption
    /// ([`Cancel`](crate::Cancel)).
    #[error(transparent)]
    Stopped(#[from] crate::cancel::Stopped),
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
    #[error("invalid correspondence: {defect}")]
    InvalidOutput {
        /// What is wrong.
        defect: OutputDefect,
    },
    /// An input is smaller than the method needs.
    #[error("{what}: {have}, at least {need} needed")]
    TooSmall {
        /// What is counted ("vertices of Y", "eigenpairs", ...).
        what: &'static str,
        /// How many there are.
        have: usize,
        /// How many the method needs.
        need: usize,
    },
    /// A mesh has several connected components where the method needs one.
    #[error("{what} has {found} connected components; the method needs one")]
    Components {
        /// Which mesh ("the mesh", "the coarse mesh").
        what: &'static str,
        /// How many components it has.
        found: usize,
    },
    /// Two points the method relates have no path between them.
    #[error("{what} {a} and {b} are not connected")]
    NotConnected {
        /// What the two are ("pool points", "samples of Y").
        what: &'static str,
        /// One of them (a vertex).
        a: u32,
        /// The other.
        b: u32,
    },
    /// A quantity that must be positive and finite is not.
    #[error("{what} is {value}, expected a positive finite value")]
    Degenerate {
        /// The quantity ("the area of Y", "eigenvalue 3").
        what: String,
        /// Its value.
        value: f64,
    },
    /// A computed quantity has non-finite entries.
    #[error("{what} has non-finite entries")]
    NonFinite {
        /// The quantity ("the functional map", "the assignment's costs").
        what: &'static str,
    },
    /// A dense factorization or eigensolver refused its matrix.
    #[error("{what}: the solver failed ({detail})")]
    SolverFailed {
        /// The system ("the functional map's normal equations").
        what: &'static str,
        /// What the solver said.
        detail: String,
    },
    /// A search had nothing to choose from.
    #[error("no {what} to start from")]
    NoCandidate {
        /// What was searched ("sign hypothesis", "initialization").
        what: &'static str,
    },
    /// A pair of the method's output has a point that is not on its shape.
    #[error("invalid correspondence: pair {pair}, on {on}: {problem}")]
    InvalidPoint {
        /// The pair's index.
        pair: usize,
        /// The shape: `Y` or `X`.
        on: &'static str,
        /// What is wrong with the point.
        problem: PointProblem,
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
    /// Why the run stopped, if this error is its stop (directly, through a
    /// mesh operation, or blamed on a shape).
    pub fn stopped(&self) -> Option<crate::cancel::Stopped> {
        match self {
            MatchError::Stopped(s) | MatchError::Mesh(MeshError::Stopped(s)) => Some(*s),
            MatchError::InShape { source, .. } => source.stopped(),
            _ => None,
        }
    }

    /// A method's parameter `name` refused for `reason`: what every
    /// `params.rs`'s `validate` returns for its first bad field.
    pub fn invalid_parameter<T>(name: &'static str, reason: String) -> Result<T, MatchError> {
        Err(MatchError::InvalidParameter { name, reason })
    }

    /// `Ok` if the parameter `name`'s `value` lies in `range`, else its
    /// [`MatchError::InvalidParameter`] ("must lie in 2..=40, got 41").
    pub fn check_range(
        name: &'static str,
        value: usize,
        range: std::ops::RangeInclusive<usize>,
    ) -> Result<(), MatchError> {
        Self::within(name, value, range, None)
    }

    /// [`MatchError::check_range`] for a range whose ends come from other
    /// fields, which the message names as `bounds` before their values
    /// ("must lie in k..=refine_k (5..=16), got 17").
    pub fn check_range_of(
        name: &'static str,
        value: usize,
        range: std::ops::RangeInclusive<usize>,
        bounds: &str,
    ) -> Result<(), MatchError> {
        Self::within(name, value, range, Some(bounds))
    }

    /// Both range checks: the range's ends, after `bounds` when given.
    fn within(
        name: &'static str,
        value: usize,
        range: std::ops::RangeInclusive<usize>,
        bounds: Option<&str>,
    ) -> Result<(), MatchError> {
        if range.contains(&value) {
            return Ok(());
        }
        let ends = format!("{}..={}", range.start(), range.end());
        let span = match bounds {
            Some(b) => format!("{b} ({ends})"),
            None => ends,
        };
        MatchError::invalid_parameter(name, format!("must lie in {span}, got {value}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_range_takes_both_ends_and_names_the_field() {
        assert!(MatchError::check_range("k", 2, 2..=40).is_ok());
        assert!(MatchError::check_range("k", 40, 2..=40).is_ok());
        for bad in [1, 41] {
            match MatchError::check_range("k_init", bad, 2..=40) {
                Err(MatchError::InvalidParameter { name, reason }) => {
                    assert_eq!(name, "k_init");
                    assert_eq!(reason, format!("must lie in 2..=40, got {bad}"));
                }
                other => panic!("{other:?}"),
            }
        }
        assert!(MatchError::check_range_of("s", 16, 5..=16, "k..=refine_k").is_ok());
        match MatchError::check_range_of("s", 17, 5..=16, "k..=refine_k") {
            Err(MatchError::InvalidParameter { name, reason }) => {
                assert_eq!(name, "s");
                assert_eq!(reason, "must lie in k..=refine_k (5..=16), got 17");
            }
            other => panic!("{other:?}"),
        }
    }
}
