//! How far a map is from an isometry, read on a few spread points of Y:
//! the mean geodesic distortion
//!
//! `sum_ij |d_X(t(y_i), t(y_j)) - d_Y(y_i, y_j)| / sum_ij d_Y(y_i, y_j)`
//!
//! over the first `n` points of Y's farthest-point subsample. A map that
//! exchanges two limbs, or reads part of the body from the other side,
//! stretches the distances between that part and the rest, which the
//! spectral energy of a small basis does not see. Geodesics by fast
//! marching; Y's distances are computed once, X's from the images of each
//! map (`O(n N log N)` per map).

use geodesics::{Engine, Method, shape_engine};
use mesh_core::{MatchError, Shape};
use std::collections::HashMap;
use std::sync::Mutex;

/// The geodesic distances among Y's probe points.
pub struct Probe {
    /// `n x n`, row-major.
    d_y: Vec<f64>,
}

impl Probe {
    /// The distances among `points` (vertices of Y) on `engine_y`.
    pub fn new(engine_y: &Engine, points: &[u32]) -> Result<Self, MatchError> {
        Ok(Self {
            d_y: among(engine_y, points)?,
        })
    }

    /// The distortion of the map sending probe point `i` to vertex
    /// `images[i]` of X (`engine_x`).
    pub fn distortion(&self, engine_x: &Engine, images: &[u32]) -> Result<f64, MatchError> {
        let d_x = among(engine_x, images)?;
        let (off, total) = d_x
            .iter()
            .zip(&self.d_y)
            .fold((0.0, 0.0), |(o, t), (a, b)| (o + (a - b).abs(), t + b));
        Ok(if total > 0.0 { off / total } else { 0.0 })
    }
}

/// Of `maps` (each sending `probe_points[i]` of Y to vertex `map[i]` of X),
/// the index of the least distorted and its distortion, with fast marching
/// on both shapes (their engines kept in the shapes' caches).
pub fn least_distorted(
    null: &Shape,
    target: &Shape,
    probe_points: &[u32],
    maps: &[Vec<u32>],
) -> Result<(usize, f64), MatchError> {
    let engine_x = shape_engine(null, Method::Fmm)?;
    let engine_y = shape_engine(target, Method::Fmm)?;
    let probe = Probe::new(&engine_y, probe_points)?;
    let mut best: Option<(usize, f64)> = None;
    for (i, map) in maps.iter().enumerate() {
        let d = probe.distortion(&engine_x, &map[..probe_points.len()])?;
        if best.is_none_or(|b| d < b.1) {
            best = Some((i, d));
        }
    }
    best.ok_or(MatchError::NoCandidate { what: "map" })
}

/// The `n x n` geodesic distances among `points` (repeated points share
/// one field).
fn among(engine: &Engine, points: &[u32]) -> Result<Vec<f64>, MatchError> {
    let n = points.len();
    let mut distinct: Vec<u32> = points.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    let slot: HashMap<u32, usize> = distinct.iter().enumerate().map(|(i, &v)| (v, i)).collect();
    // Row `slot[v]`: the distances from `v` to every point.
    let rows = Mutex::new(vec![0.0; distinct.len() * n]);
    engine
        .rows(&distinct, |i, field| {
            let mut rows = rows
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            for (j, &p) in points.iter().enumerate() {
                rows[i * n + j] = field[p as usize];
            }
        })
        .map_err(MatchError::from)?;
    let rows = rows
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let mut out = vec![0.0; n * n];
    for (i, p) in points.iter().enumerate() {
        let r = slot[p];
        out[i * n..(i + 1) * n].copy_from_slice(&rows[r * n..(r + 1) * n]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;

    #[test]
    fn the_identity_does_not_distort_and_a_scrambled_map_does() {
        let mesh = shapes::icosphere(3, 1.0);
        let topo = mesh.topology();
        let engine = Engine::new(Method::Fmm, &mesh, &topo).unwrap();
        let points: Vec<u32> = (0..24).map(|i| i * 17).collect();
        let probe = Probe::new(&engine, &points).unwrap();
        assert_eq!(probe.distortion(&engine, &points).unwrap(), 0.0);
        // Every point sent to the image of the probe point five after it.
        let mut shifted = points.clone();
        shifted.rotate_left(5);
        let d = probe.distortion(&engine, &shifted).unwrap();
        assert!(d > 0.3, "{d}");
        // The sphere's mirror (z -> -z) is an isometry: no distortion
        // beyond the discretization's.
        let positions = mesh.positions();
        let mirror: Vec<u32> = points
            .iter()
            .map(|&v| {
                let [x, y, z] = positions[v as usize];
                (0..positions.len() as u32)
                    .min_by(|&a, &b| {
                        let da = mesh_core::geometry::dist(positions[a as usize], [x, y, -z]);
                        let db = mesh_core::geometry::dist(positions[b as usize], [x, y, -z]);
                        da.total_cmp(&db)
                    })
                    .unwrap()
            })
            .collect();
        let d = probe.distortion(&engine, &mirror).unwrap();
        assert!(d < 0.02, "{d}");
    }
}
