//! # lb-matching
//!
//! LB1 and LB2 of SHREC'10: sparse correspondence from Laplace-Beltrami
//! eigenfunctions and geodesic distances, after Dubrovina & Kimmel,
//! "Matching shapes by eigendecomposition of the Laplace-Beltrami operator"
//! (3DPVT 2010). LB1 takes the graph Laplacian, LB2 the cotangent Laplacian
//! with lumped mass. The graph Laplacian is the combinatorial one (`D - A`,
//! every edge weighing 1, as SM1's hop weights): with Gaussian weights on
//! edge lengths instead, the real SHREC'10 isometry pairs average 49.6
//! against 6.8 (docs/results.md), because a tenth of their edges change
//! length by more than 30%.
//!
//! 1. Descriptors ([`descriptor`]): the first `k` eigenfunctions after the
//!    constant one, each divided by the square root of its eigenvalue
//!    (Rustamov's global point signature, unchanged under global scaling).
//! 2. Signs and order ([`match_kit::alignment::hypotheses`]): a beam search over the
//!    sign of each eigenfunction and swaps of neighbours with close
//!    eigenvalues, scored by the Chamfer distance between the two shapes'
//!    descriptor clouds. On a symmetric shape the direct and the mirrored
//!    alignment score alike; both are kept, with a few runners-up.
//! 3. Points: `n` geodesic farthest-point samples `y_i` of Y, and a pool of
//!    `P` farthest-point samples of X whose geodesic distances are computed
//!    once per null ([`pool`]). Distances on each shape are divided by its
//!    geodesic diameter, estimated the same way on both ([`pool::diameter`]).
//! 4. Assignment ([`match_kit::qap`]): for each hypothesis, each `y_i` gets `c`
//!    candidates from the pool (the most similar descriptors, no two closer
//!    than the pool's spacing), and the labels `x_i` minimize
//!
//!    `E = sum_i |f_Y(y_i) - f_X(x_i)|^2 / s^2
//!       + beta sum_{i<j} |d_Y(y_i, y_j) / D_Y - d_X(x_i, x_j) / D_X|`,
//!
//!    (`s^2`: the mean squared descriptor norm on X), solved exactly by
//!    branch and bound within a node budget. The hypothesis of lowest energy
//!    wins.
//! 5. Refinement ([`refine`]): the same energy minimized over every vertex of
//!    X within twice the pool's spacing of each match, one match at a time.
//!
//! Output: `n` sparse vertex pairs. Cost per pair: the eigenbasis of Y
//! (cached per shape), `O(k B S log S)` for the search over `S` subsample
//! points and beam `B`, `2n` fast-marching fields on Y and on X for the
//! samples and the refinement, and the branch and bound (`O(n c)` per node,
//! a few thousand nodes in practice). Per null, once: its eigenbasis and `P`
//! fast-marching fields for the pool. Memory `O(N k + P^2)`.

pub mod descriptor;
pub mod params;
pub mod pool;
pub mod refine;

pub use params::LbParams;

use geodesics::{Method, shape_engine};
use match_kit::alignment::{Alignment, hypotheses};
use match_kit::qap;
use mesh_core::sampling::{TIE_MARGIN, farthest_point_sampling_within};
use mesh_core::{
    Correspondence, Density, LaplacianKind, MatchError, Matcher, Shape, SurfacePoint, VertexId,
};
use pool::{Pool, PoolKey, ShapeData, ShapeDataKey, diameter};
use std::sync::Arc;

/// LB1 (graph Laplacian) or LB2 (cotangent Laplacian).
#[derive(Clone, Debug)]
pub struct LbMatcher {
    name: &'static str,
    kind: LaplacianKind,
    params: LbParams,
}

/// The solved assignment of one hypothesis.
struct Solved {
    /// Pool indices chosen for each point of Y.
    labels: Vec<usize>,
    energy: f64,
    nodes: u64,
    optimal: bool,
    alignment: Alignment,
}

/// The descriptor dissimilarity `|g - f|^2 / s^2`, with `s^2` the mean
/// squared descriptor norm over X's pool (so that it reads alike on every
/// shape and scale).
struct Dissimilarity {
    inv_s2: f64,
}

impl Dissimilarity {
    fn new(x: &ShapeData, pool: &Pool, k: usize) -> Self {
        let s2 = pool
            .vertices
            .iter()
            .map(|&v| x.at(v)[..k].iter().map(|a| a * a).sum::<f64>())
            .sum::<f64>()
            / pool.len() as f64;
        Self {
            inv_s2: 1.0 / s2.max(1e-300),
        }
    }

    fn between(&self, g: &[f64], f: &[f64]) -> f64 {
        self.inv_s2 * g.iter().zip(f).map(|(a, b)| (a - b) * (a - b)).sum::<f64>()
    }
}

impl LbMatcher {
    /// LB1: the graph Laplacian.
    pub fn lb1(params: LbParams) -> Result<Self, MatchError> {
        params.validate()?;
        Ok(Self {
            name: "lb1",
            kind: LaplacianKind::Combinatorial,
            params,
        })
    }

    /// LB2: the cotangent Laplacian.
    pub fn lb2(params: LbParams) -> Result<Self, MatchError> {
        params.validate()?;
        Ok(Self {
            name: "lb2",
            kind: LaplacianKind::Cotan,
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &LbParams {
        &self.params
    }

    /// Descriptors and subsample of a shape, computed once (cached).
    pub fn shape_data(&self, shape: &Shape) -> Result<Arc<ShapeData>, MatchError> {
        self.shape_data_until(shape, &mesh_core::Cancel::never())
    }

    /// [`shape_data`](Self::shape_data), stopped once `cancel` says so
    /// (nothing is cached then).
    pub fn shape_data_until(
        &self,
        shape: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Arc<ShapeData>, MatchError> {
        let p = &self.params;
        let count = p.sign_points.max(p.pool);
        let key = ShapeDataKey {
            kind: self.kind,
            dims: p.k + 1,
            count,
        };
        shape.cached(key, |key| ShapeData::new(shape, key, cancel))
    }

    /// The candidate pool of a null shape, computed once (cached).
    pub fn pool(&self, null: &Shape) -> Result<Arc<Pool>, MatchError> {
        let data = self.shape_data(null)?;
        let key = PoolKey {
            points: self.params.pool,
        };
        null.cached(key, |key| {
            let engine = shape_engine(null, Method::Fmm)?;
            Pool::new(&engine, &data.sample, key)
        })
    }

    /// Solve the assignment for one alignment.
    fn solve(
        &self,
        x: &ShapeData,
        pool: &Pool,
        y_desc: &[Vec<f64>],
        dy: &[f64],
        alignment: &Alignment,
        metric: &Dissimilarity,
    ) -> Result<Solved, MatchError> {
        let p = &self.params;
        let n = y_desc.len();
        let k = p.k;
        let g: Vec<Vec<f64>> = y_desc.iter().map(|f| alignment.apply_one(f)).collect();
        let unary = |i: usize, v: u32| metric.between(&g[i], &x.at(v)[..k]);
        // Candidates: the pool sorted by dissimilarity, thinned so that no two
        // candidates of one point lie within the pool's spacing.
        let c = p.candidates.min(pool.len());
        let separation = pool.spacing;
        let mut cand = vec![0usize; n * c];
        let mut cost = vec![0.0; n * c];
        for i in 0..n {
            let mut order: Vec<(usize, f64)> = (0..pool.len())
                .map(|a| (a, unary(i, pool.vertices[a])))
                .collect();
            order.sort_by(|a, b| a.1.total_cmp(&b.1));
            let mut chosen: Vec<(usize, f64)> = Vec::with_capacity(c);
            for &(a, u) in &order {
                if chosen.iter().all(|&(b, _)| pool.d(a, b) > separation) {
                    chosen.push((a, u));
                    if chosen.len() == c {
                        break;
                    }
                }
            }
            // A tiny pool may not have c separated points: fill with the rest.
            for &(a, u) in &order {
                if chosen.len() == c {
                    break;
                }
                if !chosen.iter().any(|&(b, _)| b == a) {
                    chosen.push((a, u));
                }
            }
            for (slot, (a, u)) in chosen.into_iter().enumerate() {
                cand[i * c + slot] = a;
                cost[i * c + slot] = u;
            }
        }
        let beta = p.distortion_weight;
        let qap = qap::Qap::new(n, c, cost, |i, a, j, b| {
            let dx = pool.d(cand[i * c + a], cand[j * c + b]) / pool.reach;
            beta * (dy[i * n + j] - dx).abs()
        })
        .ok_or(MatchError::NonFinite {
            what: "the assignment's costs (descriptors or distances)",
        })?;
        let s = qap::solve(&qap, p.max_nodes);
        Ok(Solved {
            labels: (0..n).map(|i| cand[i * c + s.assignment[i]]).collect(),
            energy: s.energy,
            nodes: s.nodes,
            optimal: s.optimal,
            alignment: alignment.clone(),
        })
    }
}

impl Matcher for LbMatcher {
    fn name(&self) -> &str {
        self.name
    }

    fn density(&self) -> Density {
        Density::Sparse
    }

    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        self.pool(shape).map(|_| ())
    }

    fn correspond(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        let p = &self.params;
        let k = p.k;
        let x = self.shape_data(null)?;
        let pool = self.pool(null)?;
        let y = self.shape_data_until(target, cancel)?;
        cancel.check()?;
        let ky = y.dims;
        // 2. Sign and order hypotheses.
        let swappable: Vec<bool> = (0..k)
            .map(|j| {
                let close = |v: &[f64]| v[j + 1] < p.swap_ratio * v[j];
                close(&x.values) || close(&y.values)
            })
            .collect();
        let xs: Vec<f64> = x
            .of_sample(p.sign_points)
            .chunks_exact(x.dims)
            .flat_map(|f| f[..k].iter().copied())
            .collect();
        let ys = y.of_sample(p.sign_points);
        let hyps = hypotheses(&xs, k, &ys, ky, &swappable, p.beam);
        // 3. Points of Y: geodesic farthest-point samples, the first one the
        // vertex farthest from vertex 0 (so the sample does not depend on
        // where vertex 0 happens to be).
        let engine_y = shape_engine(target, Method::Fmm)?;
        let n = p.points;
        let ny = target.mesh().n_vertices();
        if ny < n + 1 {
            return Err(MatchError::TooSmall {
                what: "vertices of Y",
                have: ny,
                need: n + 1,
            });
        }
        let samples: Vec<u32> =
            farthest_point_sampling_within(engine_y.as_ref(), n + 1, 0, TIE_MARGIN)?.samples[1..]
                .to_vec();
        cancel.check()?;
        let dy_raw = geodesics::sample_distances(&engine_y, &samples)?;
        cancel.check()?;
        let reach_y = diameter(&engine_y)?;
        if let Some(bad) = dy_raw.iter().position(|d| !d.is_finite()) {
            return Err(MatchError::NotConnected {
                what: "samples of Y",
                a: samples[bad / n],
                b: samples[bad % n],
            });
        }
        let dy: Vec<f64> = dy_raw.iter().map(|d| d / reach_y).collect();
        let y_desc: Vec<Vec<f64>> = samples.iter().map(|&v| y.at(v).to_vec()).collect();
        // 4. The assignment for each hypothesis.
        let metric = Dissimilarity::new(&x, &pool, k);
        let mut solved: Vec<Solved> = hyps
            .iter()
            .take(p.hypotheses)
            .map(|h| {
                cancel.check()?;
                self.solve(&x, &pool, &y_desc, &dy, h, &metric)
            })
            .collect::<Result<_, _>>()?;
        solved.sort_by(|a, b| a.energy.total_cmp(&b.energy));
        let best = solved.first().ok_or(MatchError::NoCandidate {
            what: "sign hypothesis",
        })?;
        // 5. Refinement over the vertices of X.
        let g: Vec<Vec<f64>> = y_desc.iter().map(|f| best.alignment.apply_one(f)).collect();
        let unary = |i: usize, v: u32| metric.between(&g[i], &x.at(v)[..k]);
        let terms = refine::Terms {
            unary: &unary,
            dy: &dy,
            beta: p.distortion_weight,
            reach_x: pool.reach,
        };
        let mut matched: Vec<u32> = best.labels.iter().map(|&a| pool.vertices[a]).collect();
        let engine_x = shape_engine(null, Method::Fmm)?;
        cancel.check()?;
        let (before, after) = refine::refine(
            &engine_x,
            &terms,
            &mut matched,
            2.0 * pool.spacing,
            p.refine_rounds,
        )?;
        let pairs = samples
            .iter()
            .zip(&matched)
            .map(|(&yv, &xv)| {
                (
                    SurfacePoint::Vertex(VertexId(yv)),
                    SurfacePoint::Vertex(VertexId(xv)),
                )
            })
            .collect();
        let second = solved.get(1).map_or(f64::NAN, |s| s.energy);
        Ok(Correspondence::sparse(pairs)
            .with_diagnostic("energy", after)
            .with_diagnostic("reach_x", pool.reach)
            .with_diagnostic("reach_y", reach_y)
            .with_diagnostic("energy_pool", best.energy)
            .with_diagnostic("energy_refine_start", before)
            .with_diagnostic("energy_second_hypothesis", second)
            .with_diagnostic("chamfer", best.alignment.chamfer)
            .with_diagnostic("nodes", best.nodes as f64)
            .with_diagnostic("optimal", if best.optimal { 1.0 } else { 0.0 }))
    }
}
