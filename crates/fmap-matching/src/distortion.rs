//! How far a map is from an isometry, read on a few spread points of Y:
//! the mean geodesic distortion
//!
//! `sum_ij |d_X(t(y_i), t(y_j)) - d_Y(y_i, y_j)| / sum_ij d_Y(y_i, y_j)`
//!
//! over the first `n` points of Y's farthest-point subsample, Y's
//! distances scaled by `sqrt(area_X / area_Y)` so that a global scaling
//! does not count as distortion. A map that
//! exchanges two limbs, or reads part of the body from the other side,
//! stretches the distances between that part and the rest, which the
//! spectral energy of a small basis does not see. Geodesics by fast
//! marching; Y's distances are computed once, X's from the images of each
//! map (`O(n N log N)` per map).

use geodesics::{Engine, Method, shape_engine};
use mesh_core::{MatchError, Shape};
use std::collections::HashMap;
use std::sync::Mutex;

/// The geodesic distances among Y's probe points, in X's scale.
pub struct Probe {
    /// `n x n`, row-major.
    d_y: Vec<f64>,
}

impl Probe {
    /// The distances among `points` (vertices of Y) on `engine_y`, times
    /// `scale`.
    pub fn new(engine_y: &Engine, points: &[u32], scale: f64) -> Result<Self, MatchError> {
        let among = Among::new(engine_y, points)?;
        let d_y = points
            .iter()
            .flat_map(|&a| points.iter().map(move |&b| (a, b)))
            .map(|(a, b)| scale * among.get(a, b))
            .collect();
        Ok(Self { d_y })
    }

    /// The distortion of the map sending probe point `i` to vertex
    /// `images[i]` of X, with `d_x` holding the distances among the images.
    pub fn distortion(&self, d_x: &Among, images: &[u32]) -> f64 {
        let (off, total) = images
            .iter()
            .flat_map(|&a| images.iter().map(move |&b| d_x.get(a, b)))
            .zip(&self.d_y)
            .fold((0.0, 0.0), |(o, t), (a, b)| (o + (a - b).abs(), t + b));
        if total > 0.0 { off / total } else { 0.0 }
    }
}

/// The distortion of each of `maps` (each sending `probe_points[i]` of Y
/// to vertex `map[i]` of X), with fast marching on both shapes (their
/// engines kept in the shapes' caches; one field per distinct image,
/// shared by the maps).
pub fn of_maps(
    null: &Shape,
    target: &Shape,
    probe_points: &[u32],
    maps: &[Vec<u32>],
) -> Result<Vec<f64>, MatchError> {
    let engine_x = shape_engine(null, Method::Fmm)?;
    let engine_y = shape_engine(target, Method::Fmm)?;
    let scale = (null.mesh().area() / target.mesh().area().max(f64::MIN_POSITIVE)).sqrt();
    let probe = Probe::new(&engine_y, probe_points, scale)?;
    let n = probe_points.len();
    let images: Vec<u32> = maps.iter().flat_map(|m| m[..n].iter().copied()).collect();
    let d_x = Among::new(&engine_x, &images)?;
    Ok(maps
        .iter()
        .map(|map| probe.distortion(&d_x, &map[..n]))
        .collect())
}

/// The geodesic distances between every two of a set of vertices, one
/// field per distinct vertex.
pub struct Among {
    /// Each distinct vertex, its row and column.
    slot: HashMap<u32, usize>,
    /// `m x m` for the `m` distinct vertices, row-major.
    d: Vec<f64>,
}

impl Among {
    /// The distances among `points` on `engine`.
    pub fn new(engine: &Engine, points: &[u32]) -> Result<Self, MatchError> {
        let mut distinct: Vec<u32> = points.to_vec();
        distinct.sort_unstable();
        distinct.dedup();
        let m = distinct.len();
        let d = Mutex::new(vec![0.0; m * m]);
        engine
            .rows(&distinct, |i, field| {
                let mut d = d.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
                for (j, &v) in distinct.iter().enumerate() {
                    d[i * m + j] = field[v as usize];
                }
            })
            .map_err(MatchError::from)?;
        Ok(Self {
            slot: distinct.iter().enumerate().map(|(i, &v)| (v, i)).collect(),
            d: d.into_inner()
                .unwrap_or_else(std::sync::PoisonError::into_inner),
        })
    }

    /// The distance between two of the vertices.
    ///
    /// # Panics
    /// If either is not one of the set's vertices.
    pub fn get(&self, a: u32, b: u32) -> f64 {
        self.d[self.slot[&a] * self.slot.len() + self.slot[&b]]
    }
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
        let probe = Probe::new(&engine, &points, 1.0).unwrap();
        let d_x = |images: &[u32]| Among::new(&engine, images).unwrap();
        assert_eq!(probe.distortion(&d_x(&points), &points), 0.0);
        // The same sphere twice as large: its distances in the small one's
        // scale.
        let large = shapes::icosphere(3, 2.0);
        let engine_large = Engine::new(Method::Fmm, &large, &large.topology()).unwrap();
        let probe_large = Probe::new(&engine_large, &points, 0.5).unwrap();
        assert!(probe_large.distortion(&d_x(&points), &points) < 1e-12);
        // Every point sent to the image of the probe point five after it.
        let mut shifted = points.clone();
        shifted.rotate_left(5);
        let d = probe.distortion(&d_x(&shifted), &shifted);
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
        let d = probe.distortion(&d_x(&mirror), &mirror);
        assert!(d < 0.02, "{d}");
    }
}
