//! Parameters of LB1 and LB2.

use mesh_core::MatchError;

/// Parameters, with the defaults used in the benchmark.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LbParams {
    /// Eigenfunctions in the descriptor, after the constant one (default 10).
    pub k: usize,
    /// Points matched: geodesic farthest-point samples of Y (default 10, as in
    /// SHREC'10).
    pub points: usize,
    /// Points of X the candidates are drawn from: a farthest-point sample of
    /// X, whose geodesic distances are computed once per null (default 400).
    pub pool: usize,
    /// Candidates per point of Y, the best by descriptor dissimilarity with no
    /// two closer than the pool's spacing (default 12).
    pub candidates: usize,
    /// Weight `beta` of the distortion of geodesic distances against the
    /// descriptor dissimilarity (default 2; docs/results.md has the
    /// measurements behind it).
    pub distortion_weight: f64,
    /// Points of each shape on which sign and order hypotheses are scored by
    /// Chamfer distance (default 1000).
    pub sign_points: usize,
    /// Hypotheses kept per step of the sign and order search (default 6).
    pub beam: usize,
    /// Hypotheses for which the assignment is solved; the lowest energy wins
    /// (default 4).
    pub hypotheses: usize,
    /// Two consecutive eigenfunctions may swap places between the shapes when
    /// their eigenvalues on one shape are closer than this ratio (default 1.1).
    pub swap_ratio: f64,
    /// Node budget of the branch and bound (default 2,000,000).
    pub max_nodes: u64,
    /// Rounds of the local refinement over every vertex of X near each match
    /// (default 2; 0 for none).
    pub refine_rounds: usize,
}

impl Default for LbParams {
    fn default() -> Self {
        Self {
            k: 10,
            points: 10,
            pool: 400,
            candidates: 12,
            distortion_weight: 2.0,
            sign_points: 1000,
            beam: 6,
            hypotheses: 4,
            swap_ratio: 1.1,
            max_nodes: 2_000_000,
            refine_rounds: 2,
        }
    }
}

impl LbParams {
    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), MatchError> {
        MatchError::check_range("k", self.k, 1..=16)?;
        MatchError::check_range("points", self.points, 2..=64)?;
        if self.pool < 2 {
            return MatchError::invalid_parameter(
                "pool",
                format!("must be at least 2, got {}", self.pool),
            );
        }
        MatchError::check_range("candidates", self.candidates, 1..=64)?;
        if !(self.distortion_weight >= 0.0 && self.distortion_weight.is_finite()) {
            return MatchError::invalid_parameter(
                "distortion_weight",
                format!("must be finite and >= 0, got {}", self.distortion_weight),
            );
        }
        if self.sign_points < 10 {
            return MatchError::invalid_parameter(
                "sign_points",
                format!("must be at least 10, got {}", self.sign_points),
            );
        }
        if self.beam == 0 {
            return MatchError::invalid_parameter("beam", "must be at least 1".into());
        }
        if self.hypotheses == 0 || self.hypotheses > self.beam {
            return MatchError::invalid_parameter(
                "hypotheses",
                format!(
                    "must lie in 1..=beam ({}), got {}",
                    self.beam, self.hypotheses
                ),
            );
        }
        if !(self.swap_ratio >= 1.0 && self.swap_ratio.is_finite()) {
            return MatchError::invalid_parameter(
                "swap_ratio",
                format!("must be finite and >= 1, got {}", self.swap_ratio),
            );
        }
        if self.max_nodes == 0 {
            return MatchError::invalid_parameter("max_nodes", "must be at least 1".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_fields_are_named() {
        assert!(LbParams::default().validate().is_ok());
        let named = |p: LbParams| p.validate().unwrap_err().to_string();
        let d = LbParams::default();
        assert!(named(LbParams { k: 0, ..d }).contains("`k`"));
        assert!(named(LbParams { points: 1, ..d }).contains("`points`"));
        assert!(named(LbParams { pool: 1, ..d }).contains("`pool`"));
        assert!(
            named(LbParams {
                distortion_weight: f64::NAN,
                ..d
            })
            .contains("`distortion_weight`")
        );
        assert!(named(LbParams { hypotheses: 7, ..d }).contains("`hypotheses`"));
        assert!(
            named(LbParams {
                swap_ratio: 0.5,
                ..d
            })
            .contains("`swap_ratio`")
        );
    }
}
