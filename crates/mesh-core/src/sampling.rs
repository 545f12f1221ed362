//! Farthest point sampling over any distance, behind the small
//! [`DistanceField`] trait: Euclidean here, geodesic engines in the geodesics
//! crate implement it too.
//!
//! Greedy farthest point sampling (Gonzalez 1985) picks each new sample as the
//! vertex farthest from all samples so far, which yields a 2-approximation of the
//! optimal covering radius. Cost: one distance field per sample, `O(count * F)`
//! with `F` the cost of a field.

use crate::error::{MeshError, Result};
use crate::geometry::{self, Vec3};

/// Distances from a vertex to every vertex of a shape.
pub trait DistanceField: Sync {
    /// Number of vertices.
    fn n_vertices(&self) -> usize;
    /// Fill `out` (length `n_vertices`) with the distances from `source`.
    fn distances_from(&self, source: u32, out: &mut [f64]) -> Result<()>;
}

/// Straight-line distance between vertex positions.
#[derive(Clone, Copy, Debug)]
pub struct Euclidean<'a> {
    positions: &'a [Vec3],
}

impl<'a> Euclidean<'a> {
    /// Distances between the given positions.
    pub fn new(positions: &'a [Vec3]) -> Self {
        Self { positions }
    }
}

impl DistanceField for Euclidean<'_> {
    fn n_vertices(&self) -> usize {
        self.positions.len()
    }

    fn distances_from(&self, source: u32, out: &mut [f64]) -> Result<()> {
        let s = *self
            .positions
            .get(source as usize)
            .ok_or(MeshError::InvalidParameter {
                name: "source",
                reason: format!("vertex {source} out of range"),
            })?;
        for (o, p) in out.iter_mut().zip(self.positions) {
            *o = geometry::dist(s, *p);
        }
        Ok(())
    }
}

/// The result of [`farthest_point_sampling`].
#[derive(Clone, Debug, PartialEq)]
pub struct Sampling {
    /// Sample vertices, in the order chosen.
    pub samples: Vec<u32>,
    /// `radius[i]`: distance of the farthest vertex from `samples[..=i]`, the
    /// covering radius after `i + 1` samples (non-increasing).
    pub radius: Vec<f64>,
    /// For every vertex, the index (into `samples`) of its nearest sample.
    pub nearest: Vec<u32>,
    /// For every vertex, the distance to its nearest sample.
    pub distance: Vec<f64>,
}

/// Pick `count` samples, starting from `first`. Ties go to the lowest vertex id,
/// so the result is deterministic. Vertices unreachable from the samples (at
/// infinite distance, on another component) are picked as soon as they are the
/// farthest, so every component is sampled before any is refined.
pub fn farthest_point_sampling(
    field: &dyn DistanceField,
    count: usize,
    first: u32,
) -> Result<Sampling> {
    farthest_point_sampling_within(field, count, first, 0.0)
}

/// The relative margin under which [`farthest_point_sampling_within`]
/// treats two distances as one: far above rounding and a 1e-9 jitter, far
/// below any difference a shape makes.
pub const TIE_MARGIN: f64 = 1e-6;

/// [`farthest_point_sampling`] with near-ties treated as ties: the next
/// sample is the lowest vertex id whose distance is within a relative
/// `margin` of the farthest. On a mirror-symmetric shape the two sides'
/// farthest vertices differ by rounding alone; with a margin well above
/// it (1e-6 against the 1e-9 of `runner jitter`) the choice follows the
/// shape, not its last bits.
pub fn farthest_point_sampling_within(
    field: &dyn DistanceField,
    count: usize,
    first: u32,
    margin: f64,
) -> Result<Sampling> {
    if !(0.0..1.0).contains(&margin) {
        return Err(MeshError::InvalidParameter {
            name: "margin",
            reason: format!("must lie in [0, 1), got {margin}"),
        });
    }
    let n = field.n_vertices();
    if count == 0 || count > n {
        return Err(MeshError::InvalidParameter {
            name: "count",
            reason: format!("must lie in 1..={n}, got {count}"),
        });
    }
    if first as usize >= n {
        return Err(MeshError::InvalidParameter {
            name: "first",
            reason: format!("vertex {first} out of range ({n} vertices)"),
        });
    }
    let mut distance = vec![f64::INFINITY; n];
    let mut nearest = vec![0u32; n];
    let mut row = vec![0.0; n];
    let mut samples = Vec::with_capacity(count);
    let mut radius = Vec::with_capacity(count);
    let mut next = first;
    for s in 0..count {
        samples.push(next);
        field.distances_from(next, &mut row)?;
        for v in 0..n {
            if row[v] < distance[v] {
                distance[v] = row[v];
                nearest[v] = s as u32;
            }
        }
        distance[next as usize] = 0.0;
        nearest[next as usize] = s as u32;
        let (far, r) =
            distance
                .iter()
                .enumerate()
                .fold((0usize, f64::NEG_INFINITY), |best, (v, &d)| {
                    if d > best.1 { (v, d) } else { best }
                });
        radius.push(r);
        next = if margin > 0.0 && r.is_finite() {
            let floor = r * (1.0 - margin);
            distance.iter().position(|&d| d >= floor).unwrap_or(far) as u32
        } else {
            far as u32
        };
    }
    Ok(Sampling {
        samples,
        radius,
        nearest,
        distance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn grid_corners_come_first() {
        let g = shapes::grid(10, 10, 1.0);
        let s = farthest_point_sampling(&Euclidean::new(g.positions()), 4, 0).unwrap();
        // From corner (0,0): the opposite corner, then the two others.
        assert_eq!(s.samples[0], 0);
        assert_eq!(s.samples[1], 120);
        let mut rest = s.samples[2..].to_vec();
        rest.sort();
        assert_eq!(rest, vec![10, 110]);
        assert!(s.radius.windows(2).all(|w| w[1] <= w[0]));
        assert!((s.radius[0] - 200f64.sqrt()).abs() < 1e-12);
        // Covering: every vertex within the final radius of its nearest sample.
        assert!(s.distance.iter().all(|&d| d <= s.radius[3] + 1e-12));
    }

    #[test]
    fn rejects_bad_counts() {
        let g = shapes::grid(2, 2, 1.0);
        let e = Euclidean::new(g.positions());
        assert!(farthest_point_sampling(&e, 0, 0).is_err());
        assert!(farthest_point_sampling(&e, 10, 0).is_err());
        assert!(farthest_point_sampling(&e, 2, 99).is_err());
        assert_eq!(farthest_point_sampling(&e, 9, 0).unwrap().radius[8], 0.0);
    }

    #[test]
    fn a_near_tie_goes_to_the_lower_id_whichever_side_the_rounding_favours() {
        // A symmetric grid from its centre-line vertex 5 (of row 0): the
        // two far corners 110 and 120 tie; moved by 1e-9 either way, the
        // plain search follows the move, the one within a margin does not.
        let g = shapes::grid(10, 10, 1.0);
        let first_after = |dx: f64, margin: f64| {
            let mut p = g.positions().to_vec();
            p[120][0] += dx;
            farthest_point_sampling_within(&Euclidean::new(&p), 2, 5, margin)
                .unwrap()
                .samples[1]
        };
        assert_eq!(first_after(1e-9, 0.0), 120);
        assert_eq!(first_after(-1e-9, 0.0), 110);
        assert_eq!(first_after(1e-9, TIE_MARGIN), 110);
        assert_eq!(first_after(-1e-9, TIE_MARGIN), 110);
        let e = Euclidean::new(g.positions());
        assert!(farthest_point_sampling_within(&e, 2, 0, 1.0).is_err());
        assert!(farthest_point_sampling_within(&e, 2, 0, f64::NAN).is_err());
    }
}
