//! # gmds
//!
//! GMDS of SHREC'10: generalized multidimensional scaling after Bronstein,
//! Bronstein & Kimmel, "Generalized multidimensional scaling: a framework for
//! isometry-invariant partial surface matching" (PNAS 2006), initialized by
//! branch and bound as in Raviv et al. (2007).
//!
//! 1. Points: `N` geodesic farthest-point samples `y_i` of Y (50 by default)
//!    with their geodesic distances `delta_ij` (fast marching on Y), scaled
//!    by `sqrt(area(X') / area(Y))` so that a global scaling of Y costs
//!    nothing.
//! 2. Target ([`coarse`]): X decimated to `M` vertices (2000 by default,
//!    [`mesh_core::remesh::decimate`]) with all `M x M` geodesic distances, once per
//!    null; the distance between two points on faces is interpolated
//!    bilinearly in their barycentric weights. Memory `O(M^2)`, never the
//!    full mesh's `N x N`.
//! 3. Initialization: `n_0` points (10) are assigned to `c` (60)
//!    farthest-point samples of X' minimizing the stress among them,
//!    `sum_{i<j} (delta_ij - d_X'(x_i, x_j))^2`, by the branch and bound of
//!    [`match_kit::qap`] (exact within its node budget). Two restarts, the
//!    first on points `0..n_0` and the second on points `n_0..2 n_0`, each
//!    carried through step 4; the lower final stress wins.
//! 4. Multi-resolution minimization ([`optimize`]): the number of points
//!    doubles from `n_0` up to `N`; each new point starts at the vertex of X'
//!    that best fits its distances to the points already placed, then all
//!    points minimize the stress
//!    `sigma = sum_{i<j} (delta_ij - d_X'(x_i, x_j))^2`
//!    by exact per-point minimization over their barycentric coordinates,
//!    crossing edges into neighbouring faces, until a sweep gains less than a
//!    tolerance. The stress never increases.
//! 5. Output: each `x_i`, a point of X', carried onto X by its closest point
//!    ([`mesh_core::remesh::surface::Projector::locate`]): `N` sparse pairs (vertex of
//!    Y, point on a face of X).
//!
//! The stress is invariant under every isometry of X, so a left-right
//! symmetric X has two equally good answers; the evaluation accepts either.
//!
//! Cost per pair: `2N` fast-marching fields on Y, the branch and bound, and
//! `O(S N^2)` for `S` sweeps. Per null, once: the decimation and `M` fields
//! on X'.

pub mod coarse;
pub mod optimize;
pub mod params;

pub use params::GmdsParams;

use coarse::{Coarse, CoarseKey, Point};
use geodesics::{Method, shape_engine};
use match_kit::qap;
use mesh_core::remesh::surface::Projector;
use mesh_core::sampling::{TIE_MARGIN, farthest_point_sampling_within};
use mesh_core::{Correspondence, Density, MatchError, Matcher, Shape, SurfacePoint, VertexId};
use std::sync::Arc;

/// Rounds of jumps and local minimization per resolution at most.
const MAX_JUMP_ROUNDS: usize = 10;

/// The GMDS matcher.
#[derive(Clone, Debug)]
pub struct GmdsMatcher {
    params: GmdsParams,
}

/// A solved pair, on the coarse X.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Vertices of Y matched.
    pub samples: Vec<u32>,
    /// Their places on X'.
    pub points: Vec<Point>,
    /// Stress before the first sweep and after each, per resolution.
    pub history: Vec<Vec<f64>>,
    /// Branch-and-bound nodes, and whether it proved its answer optimal.
    pub nodes: u64,
    /// See `nodes`.
    pub optimal: bool,
    /// `sum delta_ij^2` over the pairs, to read the stress relative to it.
    pub norm: f64,
}

impl GmdsMatcher {
    /// GMDS with validated parameters.
    pub fn new(params: GmdsParams) -> Result<Self, MatchError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The parameters.
    pub fn params(&self) -> &GmdsParams {
        &self.params
    }

    /// The coarse X of a null, computed once (cached).
    pub fn coarse(&self, null: &Shape) -> Result<Arc<Coarse>, MatchError> {
        let key = CoarseKey {
            vertices: self.params.coarse_vertices,
            samples: self.params.init_candidates,
        };
        let topo = null.topology()?;
        null.cached(key, |key| {
            Coarse::new(null.mesh(), &topo, key.vertices, key.samples)
        })
    }

    /// Solve on the coarse X: everything but the final projection. Stopped
    /// with [`MatchError::Stopped`] once `cancel` says so.
    pub fn solve(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Solution, MatchError> {
        let p = &self.params;
        let coarse = self.coarse(null)?;
        let engine = shape_engine(target, Method::Fmm)?;
        let ny = target.mesh().n_vertices();
        let n = p.points;
        if ny < n + 1 {
            return Err(MatchError::TooSmall {
                what: "vertices of Y",
                have: ny,
                need: n + 1,
            });
        }
        if coarse.m() < n {
            return Err(MatchError::TooSmall {
                what: "vertices of the coarse X",
                have: coarse.m(),
                need: n,
            });
        }
        // 1. Samples of Y, the first the vertex farthest from vertex 0.
        let samples: Vec<u32> =
            farthest_point_sampling_within(engine.as_ref(), n + 1, 0, TIE_MARGIN)?.samples[1..]
                .to_vec();
        cancel.check()?;
        let mut delta = geodesics::sample_distances(&engine, &samples)?;
        if let Some(bad) = delta.iter().position(|d| !d.is_finite()) {
            return Err(MatchError::NotConnected {
                what: "samples of Y",
                a: samples[bad / n],
                b: samples[bad % n],
            });
        }
        let scale = (coarse.mesh.area() / target.mesh().area()).sqrt();
        if !scale.is_finite() || scale <= 0.0 {
            return Err(MatchError::Degenerate {
                what: "the area ratio of X to Y".into(),
                value: scale * scale,
            });
        }
        for d in &mut delta {
            *d *= scale;
        }
        let norm: f64 = (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .map(|(i, j)| delta[i * n + j] * delta[i * n + j])
            .sum();
        // 3-4. From each initialization, coarse to fine; the lowest stress wins.
        let mut best: Option<Run> = None;
        for r in 0..p.restarts {
            // Restart r initializes on points r n_0 .. (r + 1) n_0 (wrapping),
            // so that each starts from other points of Y.
            let n0 = p.init_points;
            let first: Vec<usize> = (0..n0).map(|k| (r * n0 + k) % n).collect();
            let mut order = first.clone();
            order.extend((0..n).filter(|i| !first.contains(i)));
            cancel.check()?;
            let run = self.run(&coarse, &delta, n, &order, cancel)?;
            if best.as_ref().is_none_or(|b| run.stress < b.stress) {
                best = Some(run);
            }
        }
        let best = best.ok_or(MatchError::NoCandidate {
            what: "initialization",
        })?;
        Ok(Solution {
            samples,
            points: best.points,
            history: best.history,
            nodes: best.nodes,
            optimal: best.optimal,
            norm,
        })
    }

    /// One initialization and the coarse-to-fine minimization, with the
    /// points taken in `order` (the first `init_points` initialized by branch
    /// and bound); the points come back in sample order.
    fn run(
        &self,
        coarse: &Coarse,
        delta: &[f64],
        n: usize,
        order: &[usize],
        cancel: &mesh_core::Cancel,
    ) -> Result<Run, MatchError> {
        let p = &self.params;
        // delta in the order of this run.
        let mut d = vec![0.0; n * n];
        for (a, &i) in order.iter().enumerate() {
            for (b, &j) in order.iter().enumerate() {
                d[a * n + b] = delta[i * n + j];
            }
        }
        let n0 = p.init_points;
        let cands = &coarse.samples;
        let c = cands.len();
        let problem = qap::Qap::new(n0, c, vec![0.0; n0 * c], |i, a, j, b| {
            let r = d[i * n + j] - coarse.d(cands[a], cands[b]);
            r * r
        })
        .ok_or(MatchError::NonFinite {
            what: "the initialization's costs",
        })?;
        let init = qap::solve(&problem, p.max_nodes);
        let mut points: Vec<Point> = init
            .assignment
            .iter()
            .map(|&a| coarse.at_vertex(cands[a]))
            .collect();
        let mut history = Vec::new();
        let mut active = n0;
        loop {
            let mut h = Vec::new();
            for _ in 0..MAX_JUMP_ROUNDS {
                cancel.check()?;
                h.extend(optimize::minimize(
                    coarse,
                    &d,
                    n,
                    &mut points,
                    p.max_sweeps,
                    p.tolerance,
                    p.max_hops,
                ));
                if optimize::jump(coarse, &d, n, &mut points) == 0 {
                    break;
                }
            }
            history.push(h);
            if active == n {
                break;
            }
            let next = ((active as f64 * p.growth).round() as usize).clamp(active + 1, n);
            for i in active..next {
                let x = optimize::place(coarse, &d, n, &points, i);
                points.push(x);
            }
            active = next;
        }
        let stress = optimize::stress(coarse, &d, n, &points);
        let mut by_sample = points.clone();
        for (a, &i) in order.iter().enumerate() {
            by_sample[i] = points[a];
        }
        Ok(Run {
            points: by_sample,
            history,
            stress,
            nodes: init.nodes,
            optimal: init.optimal,
        })
    }
}

/// The outcome of one initialization.
struct Run {
    points: Vec<Point>,
    history: Vec<Vec<f64>>,
    stress: f64,
    nodes: u64,
    optimal: bool,
}

impl Matcher for GmdsMatcher {
    fn name(&self) -> &str {
        "gmds"
    }

    fn density(&self) -> Density {
        Density::Sparse
    }

    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        self.coarse(shape).map(|_| ())
    }

    fn correspond(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        let s = self.solve(null, target, cancel)?;
        cancel.check()?;
        let coarse = self.coarse(null)?;
        let topo = null.topology()?;
        let projector = Projector::new(null.mesh(), &topo);
        let pairs = s
            .samples
            .iter()
            .zip(&s.points)
            .map(|(&y, x)| {
                (
                    SurfacePoint::Vertex(VertexId(y)),
                    projector.locate(coarse.position(x)),
                )
            })
            .collect();
        let last = s
            .history
            .last()
            .and_then(|h| h.last())
            .copied()
            .unwrap_or(f64::NAN);
        let sweeps: usize = s.history.iter().map(|h| h.len() - 1).sum();
        Ok(Correspondence::sparse(pairs)
            .with_diagnostic("stress", last)
            .with_diagnostic("relative_stress", (last / s.norm).sqrt())
            .with_diagnostic("sweeps", sweeps as f64)
            .with_diagnostic("nodes", s.nodes as f64)
            .with_diagnostic("optimal", if s.optimal { 1.0 } else { 0.0 }))
    }
}
