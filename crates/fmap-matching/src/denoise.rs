//! Gaussian noise in the basis: noise on every vertex adds area at the scale
//! of the edges (the reconstruction's horse grows by 30% at noise strength
//! 3), which the low eigenfunctions do not see, so `lambda_i * area` and
//! with it the descriptors read at X's energies no longer agree with X's.
//! When Y is much rougher than its null, fm builds the bases of both
//! shapes smoothed alike by Taubin's non-shrinking filter (Taubin 1995: a
//! step `lambda = 0.5` towards the neighbours' centroid, then `mu = -0.53`
//! away from it; X smoothed too, so that the two bases again describe
//! surfaces of the same smoothness); the meshes, their vertices and their
//! connectivity are kept, so the map is still one between their vertices.
//!
//! How rough a mesh is: the median over its interior vertices of
//! [`outliers::spike_ratios`] (distance to the ring's centroid over the
//! ring's edges). On a smooth mesh that is a curvature term, the edge
//! length over the curvature radius, so it grows like `1 / sqrt(n)` when
//! a shape is resampled to `n` vertices; noise of a fixed fraction of the
//! edge length adds a term that does not depend on `n`. Y is compared with
//! X at X's resolution: `roughness(Y) * sqrt(n_Y / n_X)` against
//! `roughness(X)`.

use crate::outliers;
use mesh_core::geometry::{self, Vec3};
use mesh_core::{CacheKey, MatchError, Shape, Topology, TriMesh};
use std::sync::Arc;

/// Taubin's smoothing step towards the neighbours' centroid.
pub const LAMBDA: f64 = 0.5;
/// Taubin's step away from it, which undoes the shrinking.
pub const MU: f64 = -0.53;

/// The median spike ratio over the interior vertices (0 for a mesh without
/// interior vertices).
pub fn roughness(mesh: &TriMesh, topo: &Topology) -> f64 {
    let boundary = topo.boundary_vertices();
    let mut r: Vec<f64> = outliers::spike_ratios(mesh, topo)
        .into_iter()
        .zip(&boundary)
        .filter(|&(_, &b)| !b)
        .map(|(r, _)| r)
        .collect();
    if r.is_empty() {
        return 0.0;
    }
    let mid = r.len() / 2;
    *r.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// How much rougher `y` is than `x`, at `x`'s resolution (1 for two meshes
/// alike; infinite when `x` has no roughness to compare with).
pub fn roughness_ratio(x: &TriMesh, topo_x: &Topology, y: &TriMesh, topo_y: &Topology) -> f64 {
    ratio_at_resolution(
        roughness(x, topo_x),
        x.n_vertices(),
        roughness(y, topo_y),
        y.n_vertices(),
    )
}

/// [`roughness_ratio`] from the two roughnesses and vertex counts.
fn ratio_at_resolution(rx: f64, nx: usize, ry: f64, ny: usize) -> f64 {
    let resolution = (ny as f64 / nx.max(1) as f64).sqrt();
    if rx > 0.0 {
        ry * resolution / rx
    } else if ry > 0.0 {
        f64::INFINITY
    } else {
        1.0
    }
}

/// The positions after `steps` of Taubin's filter with uniform weights
/// (each step one move towards the centroid of the vertex's neighbours by
/// [`LAMBDA`], one away by [`MU`]). Vertices without neighbours stay.
pub fn taubin(mesh: &TriMesh, topo: &Topology, steps: usize) -> Vec<Vec3> {
    let mut p = mesh.positions().to_vec();
    let mut next = p.clone();
    for _ in 0..steps {
        for factor in [LAMBDA, MU] {
            for (v, out) in next.iter_mut().enumerate() {
                let ring = topo.vertex_neighbors.row(v);
                if ring.is_empty() {
                    *out = p[v];
                    continue;
                }
                let sum = ring
                    .iter()
                    .fold([0.0; 3], |c, &u| geometry::add(c, p[u as usize]));
                let centroid = geometry::scale(sum, 1.0 / ring.len() as f64);
                *out = geometry::add(p[v], geometry::scale(geometry::sub(centroid, p[v]), factor));
            }
            std::mem::swap(&mut p, &mut next);
        }
    }
    p
}

/// The cache key of a shape's roughness.
#[derive(Debug, Hash, PartialEq, Eq)]
struct RoughnessKey;

impl CacheKey for RoughnessKey {
    type Value = f64;
}

/// A shape's [`roughness`], computed once (a null's serves all its pairs).
fn shape_roughness(shape: &Shape) -> Result<f64, MatchError> {
    let r = shape.cached(RoughnessKey, |_| {
        Ok(roughness(shape.mesh(), &*shape.topology()?))
    })?;
    Ok(*r)
}

/// The cache key of a shape smoothed by a number of Taubin steps.
#[derive(Debug, Hash, PartialEq, Eq)]
struct SmoothedKey(usize);

impl CacheKey for SmoothedKey {
    type Value = Shape;
}

/// `shape` after `steps` of [`taubin`], a shape of its own (its basis is
/// cached there), computed once per shape.
pub fn smoothed(shape: &Shape, steps: usize) -> Result<Arc<Shape>, MatchError> {
    shape.cached(SmoothedKey(steps), |&SmoothedKey(steps)| {
        let topo = shape.topology()?;
        let positions = taubin(shape.mesh(), &topo, steps);
        Ok(Shape::new(
            format!("{} (smoothed)", shape.name()),
            shape.mesh().with_positions(positions)?,
        ))
    })
}

/// The pair of shapes whose bases fm computes.
pub struct Denoised {
    /// Both shapes smoothed alike (X, Y), or `None` when Y is not much
    /// rougher than X.
    pub smoothed: Option<[Arc<Shape>; 2]>,
    /// How much rougher Y is than X ([`roughness_ratio`]).
    pub roughness_ratio: f64,
}

/// When `target` is more than `threshold` times rougher than `null`, both
/// smoothed by `steps` of [`taubin`] (each cached with its shape).
pub fn pair(
    null: &Shape,
    target: &Shape,
    threshold: f64,
    steps: usize,
) -> Result<Denoised, MatchError> {
    let ratio = ratio_at_resolution(
        shape_roughness(null)?,
        null.mesh().n_vertices(),
        shape_roughness(target)?,
        target.mesh().n_vertices(),
    );
    let smoothed = if ratio > threshold {
        Some([smoothed(null, steps)?, smoothed(target, steps)?])
    } else {
        None
    };
    Ok(Denoised {
        smoothed,
        roughness_ratio: ratio,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes::icosphere;

    /// The unit icosphere with every vertex moved along its radius by a
    /// pseudo-random fraction of `amplitude` mean edges, either way.
    fn noisy_sphere(amplitude: f64) -> TriMesh {
        let m = icosphere(4, 1.0);
        let h = m.mean_edge_length();
        let p: Vec<Vec3> = m
            .positions()
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let u = ((i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11) as f64
                    / (1u64 << 53) as f64;
                geometry::scale(v, 1.0 + amplitude * h * (2.0 * u - 1.0))
            })
            .collect();
        m.with_positions(p).unwrap()
    }

    #[test]
    fn noise_makes_a_mesh_rougher_and_smoothing_takes_it_back() {
        let clean = icosphere(4, 1.0);
        let noisy = noisy_sphere(0.5);
        let (tc, tn) = (clean.topology(), noisy.topology());
        let before = roughness_ratio(&clean, &tc, &noisy, &tn);
        assert!(before > 2.0, "noise should raise the roughness: {before}");
        let smoothed = noisy.with_positions(taubin(&noisy, &tn, 20)).unwrap();
        let after = roughness_ratio(&clean, &tc, &smoothed, &tn);
        assert!(after < 1.2, "smoothing should take it back: {after}");
        // Taubin's filter does not shrink: the mean radius stays within 1%.
        let radius = smoothed
            .positions()
            .iter()
            .map(|&v| geometry::norm(v))
            .sum::<f64>()
            / smoothed.n_vertices() as f64;
        assert!((radius - 1.0).abs() < 0.01, "mean radius {radius}");
    }

    #[test]
    fn a_mesh_alike_its_null_is_not_rougher() {
        let m = icosphere(4, 2.0);
        let t = m.topology();
        assert!((roughness_ratio(&m, &t, &m, &t) - 1.0).abs() < 1e-12);
        // A coarser sampling of the same sphere, at the finer one's resolution.
        let coarse = icosphere(3, 1.0);
        let r = roughness_ratio(&m, &t, &coarse, &coarse.topology());
        assert!((0.7..1.3).contains(&r), "coarser sphere: {r}");
    }
}
