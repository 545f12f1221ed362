//! Parameters of GMDS.

use mesh_core::MatchError;

/// Parameters, with the defaults used in the benchmark.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GmdsParams {
    /// Points of Y matched: geodesic farthest-point samples (default 50, as in
    /// SHREC'10).
    pub points: usize,
    /// Vertices of the coarse version of X on which the points move and
    /// between whose vertices all geodesic distances are stored (default
    /// 2000: a 2000 x 2000 matrix, 32 MB).
    pub coarse_vertices: usize,
    /// Points placed by the branch and bound (default 10).
    pub init_points: usize,
    /// Candidates for each of them: farthest-point samples of the coarse X
    /// (default 60).
    pub init_candidates: usize,
    /// Node budget of the branch and bound (default 2,000,000).
    pub max_nodes: u64,
    /// Initializations, each on other points of Y (default 2); the lowest
    /// final stress wins.
    pub restarts: usize,
    /// Factor by which the number of points grows from one resolution to the
    /// next, up to `points` (default 2).
    pub growth: f64,
    /// Sweeps of the optimizer at most per resolution (default 100).
    pub max_sweeps: usize,
    /// A resolution stops when a sweep lowers the stress by less than this
    /// fraction (default 1e-6).
    pub tolerance: f64,
    /// Faces a point may cross in one step (default 16).
    pub max_hops: usize,
}

impl Default for GmdsParams {
    fn default() -> Self {
        Self {
            points: 50,
            coarse_vertices: 2000,
            init_points: 10,
            init_candidates: 60,
            max_nodes: 2_000_000,
            restarts: 2,
            growth: 2.0,
            max_sweeps: 100,
            tolerance: 1e-6,
            max_hops: 16,
        }
    }
}

impl GmdsParams {
    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), MatchError> {
        MatchError::check_range("points", self.points, 3..=1000)?;
        MatchError::check_range("coarse_vertices", self.coarse_vertices, 100..=6000)?;
        if !(2..=self.points).contains(&self.init_points) || self.init_points > 12 {
            return MatchError::invalid_parameter(
                "init_points",
                format!("must lie in 2..=min(12, points), got {}", self.init_points),
            );
        }
        MatchError::check_range("init_candidates", self.init_candidates, 2..=200)?;
        if self.max_nodes == 0 {
            return MatchError::invalid_parameter("max_nodes", "must be at least 1".into());
        }
        if !(self.growth > 1.0 && self.growth.is_finite()) {
            return MatchError::invalid_parameter(
                "growth",
                format!("must be finite and > 1, got {}", self.growth),
            );
        }
        if self.restarts == 0 {
            return MatchError::invalid_parameter("restarts", "must be at least 1".into());
        }
        if self.max_sweeps == 0 {
            return MatchError::invalid_parameter("max_sweeps", "must be at least 1".into());
        }
        if !(self.tolerance >= 0.0 && self.tolerance.is_finite()) {
            return MatchError::invalid_parameter(
                "tolerance",
                format!("must be finite and >= 0, got {}", self.tolerance),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_fields_are_named() {
        let d = GmdsParams::default();
        assert!(d.validate().is_ok());
        let named = |p: GmdsParams| p.validate().unwrap_err().to_string();
        assert!(named(GmdsParams { points: 2, ..d }).contains("`points`"));
        assert!(
            named(GmdsParams {
                coarse_vertices: 10,
                ..d
            })
            .contains("`coarse_vertices`")
        );
        assert!(
            named(GmdsParams {
                init_points: 1,
                ..d
            })
            .contains("`init_points`")
        );
        assert!(named(GmdsParams { growth: 1.0, ..d }).contains("`growth`"));
        assert!(
            named(GmdsParams {
                tolerance: f64::NAN,
                ..d
            })
            .contains("`tolerance`")
        );
    }
}
