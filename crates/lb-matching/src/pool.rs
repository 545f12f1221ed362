//! Per-shape precomputation: descriptors, subsamples, and the candidate pool
//! of a null with its geodesic distances.

use crate::descriptor::global_point_signature;
use geodesics::{Engine, Source};
use mesh_core::sampling::{Euclidean, TIE_MARGIN, farthest_point_sampling_within};
use mesh_core::{CacheKey, LaplacianKind, MatchError, Shape};

/// The parameters [`ShapeData`] depends on: its key in the shape's cache.
#[derive(Clone, Debug, Hash, PartialEq, Eq)]
pub struct ShapeDataKey {
    /// The Laplacian of the descriptors.
    pub kind: LaplacianKind,
    /// Descriptor dimensions.
    pub dims: usize,
    /// Points of the farthest-point sample.
    pub count: usize,
}

impl CacheKey for ShapeDataKey {
    type Value = ShapeData;
}

/// The key of a null's [`Pool`]: its size. The pool is the first `points`
/// of the shape's Euclidean farthest-point sample, which depends on nothing
/// else (every prefix of the sample is itself the sample of that size), so
/// LB1 and LB2 share it.
#[derive(Clone, Debug, Hash, PartialEq, Eq)]
pub struct PoolKey {
    /// Pool points.
    pub points: usize,
}

impl CacheKey for PoolKey {
    type Value = Pool;
}

/// What the LB methods need of any shape, computed once.
#[derive(Debug)]
pub struct ShapeData {
    /// Descriptor dimensions stored (`k + 1`: one spare for order swaps).
    pub dims: usize,
    /// `n x dims` descriptors.
    pub descriptors: Vec<f64>,
    /// The eigenvalues of the descriptor's eigenfunctions.
    pub values: Vec<f64>,
    /// A Euclidean farthest-point sample (deterministic, from vertex 0);
    /// every prefix is itself a farthest-point sample.
    pub sample: Vec<u32>,
}

impl ShapeData {
    /// Compute for `shape` with `key.dims` descriptor dimensions of
    /// `key.kind` and a sample of `key.count` points (fewer on a smaller mesh).
    pub fn new(
        shape: &Shape,
        key: &ShapeDataKey,
        cancel: &mesh_core::Cancel,
    ) -> Result<Self, MatchError> {
        let &ShapeDataKey { kind, dims, count } = key;
        let op = shape.operator(kind)?;
        let skip = op.null_space.len();
        if skip != 1 {
            return Err(MatchError::Components {
                what: "the mesh",
                found: skip,
            });
        }
        let basis = shape.eigenbasis_until(kind, dims + skip, cancel)?;
        let descriptors = global_point_signature(&basis, skip, dims)?;
        let values = basis.values[skip..skip + dims].to_vec();
        let mesh = shape.mesh();
        let count = count.min(mesh.n_vertices());
        let sample = farthest_point_sampling_within(
            &Euclidean::new(mesh.positions()),
            count,
            0,
            TIE_MARGIN,
        )?
        .samples;
        Ok(Self {
            dims,
            descriptors,
            values,
            sample,
        })
    }

    /// The descriptor of vertex `v`.
    pub fn at(&self, v: u32) -> &[f64] {
        let d = self.dims;
        &self.descriptors[v as usize * d..v as usize * d + d]
    }

    /// The descriptors of the first `count` sample points.
    pub fn of_sample(&self, count: usize) -> Vec<f64> {
        self.sample
            .iter()
            .take(count)
            .flat_map(|&v| self.at(v).iter().copied())
            .collect()
    }
}

/// Farthest finite vertex from `v`, and its distance.
fn farthest(engine: &Engine, v: u32, row: &mut [f64]) -> Result<(u32, f64), MatchError> {
    engine.distances(&[Source::Vertex(v)], row)?;
    Ok(row
        .iter()
        .enumerate()
        .filter(|(_, d)| d.is_finite())
        .fold(
            (v, 0.0),
            |b, (u, &d)| if d > b.1 { (u as u32, d) } else { b },
        ))
}

/// The geodesic diameter estimated by repeated farthest-point sweeps: from
/// the vertex farthest from vertex 0, go to the farthest vertex from the
/// current one while that distance grows (at most 8 sweeps). The same
/// procedure on both shapes, so that their normalizations agree: the largest
/// distance from a set of samples would depend on the sample size.
pub fn diameter(engine: &Engine) -> Result<f64, MatchError> {
    let mut row = vec![0.0; engine.n_vertices()];
    let (mut a, _) = farthest(engine, 0, &mut row)?;
    let mut best = 0.0;
    for _ in 0..8 {
        let (b, d) = farthest(engine, a, &mut row)?;
        if d <= best {
            break;
        }
        best = d;
        a = b;
    }
    if !(best.is_finite() && best > 0.0) {
        return Err(MatchError::Degenerate {
            what: "the geodesic diameter".into(),
            value: best,
        });
    }
    Ok(best)
}

/// The candidate pool of a null shape: the first points of its sample with
/// their geodesic distances.
#[derive(Debug)]
pub struct Pool {
    /// Pool vertices.
    pub vertices: Vec<u32>,
    /// `P x P` geodesic distances.
    pub distances: Vec<f64>,
    /// The shape's geodesic diameter (the normalization, see [`diameter`]).
    pub reach: f64,
    /// Median distance from a pool point to its nearest other pool point.
    pub spacing: f64,
}

impl Pool {
    /// The pool of the first `key.points` points of `sample`.
    pub fn new(engine: &Engine, sample: &[u32], key: &PoolKey) -> Result<Self, MatchError> {
        let vertices: Vec<u32> = sample.iter().take(key.points).copied().collect();
        let p = vertices.len();
        if p < 2 {
            return Err(MatchError::TooSmall {
                what: "pool points",
                have: p,
                need: 2,
            });
        }
        let distances = geodesics::sample_distances(engine, &vertices)?;
        let reach = diameter(engine)?;
        if let Some(bad) = distances.iter().position(|d| !d.is_finite()) {
            return Err(MatchError::NotConnected {
                what: "pool points",
                a: vertices[bad / p],
                b: vertices[bad % p],
            });
        }
        let mut nearest: Vec<f64> = (0..p)
            .map(|i| {
                (0..p)
                    .filter(|&j| j != i)
                    .map(|j| distances[i * p + j])
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        nearest.sort_by(f64::total_cmp);
        let spacing = nearest[p / 2];
        Ok(Self {
            vertices,
            distances,
            reach,
            spacing,
        })
    }

    /// Number of pool points.
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Whether the pool is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// Distance between pool points `a` and `b`.
    pub fn d(&self, a: usize, b: usize) -> f64 {
        self.distances[a * self.len() + b]
    }
}
