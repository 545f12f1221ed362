//! # spectral-matching
//!
//! SM1 and SM2 of SHREC'10: spectral graph matching after Mateus, Horaud,
//! Knossow, Cuzzolin and Boyer, "Articulated shape matching using Laplacian
//! eigenfunctions and unsupervised point registration" (CVPR 2008), with the
//! refinements of Knossow et al. (2009) and Horaud et al. (2010).
//!
//! 1. Embedding: the mesh as a graph with Gaussian weights
//!    `w = exp(-d^2 / sigma^2)` on the local shortest-path distance `d`
//!    between adjacent vertices, `sigma` chosen so that the weights sit at 0.5:
//!    by default `d` counts edges (1 for every edge, every weight 0.5);
//!    [`EdgeDistance::Length`] takes Euclidean edge lengths with `sigma` =
//!    median length / `sqrt(ln 2)` instead. SM1 takes the unnormalized
//!    Laplacian `L = D - A`, SM2 the normalized `D^-1/2 (D - A) D^-1/2`. The
//!    embedding is the `k` eigenvectors `u_i` after the null one, by default
//!    as the commute-time embedding `u_i / sqrt(lambda_i)` scaled to unit
//!    mean squared norm ([`Scaling`]), each point then projected onto the unit
//!    hypersphere (Sharma, Horaud and Mateus).
//! 2. Alignment ([`align`]): eigenvector `j` of Y is paired with eigenvector
//!    `perm[j]` of X, with a sign, by the Hungarian algorithm on the L2
//!    distances between the eigenvectors' value densities (the
//!    "eigensignatures"). Near-degenerate eigenvectors exchange and mix
//!    between samplings of a shape, which no density tells apart; so every
//!    order and sign of the first five is scored by the Chamfer distance
//!    between small subsamples of the two embeddings, and the best
//!    [`CANDIDATES`] start a short registration each.
//! 3. Registration ([`em`]): EM with the vertices of X as observations and the
//!    aligned vertices of Y as Gaussian centres plus a uniform outlier
//!    cluster, for an orthogonal transform. The [`FINALISTS`] most likely
//!    short registrations are registered on more points and refined (step 4);
//!    the one whose refined embeddings lie closest is kept.
//! 4. Output and refinement: every vertex of Y matched to the vertex of X
//!    nearest to its registered embedding (a kd-tree query), then the
//!    embedding grown to `refine_k` dimensions, the orthogonal transform
//!    re-estimated from the map by Procrustes and the map re-assigned at
//!    each step: a dense map.
//!
//! Cost: the eigenvectors (shift-invert Lanczos, cached per shape), `O(k^2 B)`
//! for the densities, `O(5! 2^5 S log S)` for the Chamfer search on `S`
//! points, `O(I N' m log M)` for `I` EM iterations on `N'`
//! subsampled observations with `m` neighbours each, `O(M log N)` for the
//! assignment. Memory `O((N + M) k)`.

pub mod align;
pub mod em;
pub mod params;

pub use params::{EdgeDistance, Scaling, SmParams};

use mesh_core::Eigenbasis;
use mesh_core::knn::NearestNeighbors;
use mesh_core::laplacian::{gaussian_edge_weights, graph_operator};
use mesh_core::sampling::{Euclidean, farthest_point_sampling};
use mesh_core::spectrum::{SpectrumParams, eigenbasis};
use mesh_core::{Correspondence, Density, LaplacianKind, MatchError, Matcher, Shape};
use std::sync::Arc;

/// Points of each shape's subsample on which alignments are scored.
const SEARCH_POINTS: usize = 200;
/// EM iterations of each candidate alignment's trial registration.
const TRIAL_ITERATIONS: usize = 20;
/// Columns whose every order and sign is searched (`5! 2^5` alignments);
/// later columns keep the densities' choice.
const SEARCHED_COLUMNS: usize = 5;
/// Alignments, the best by Chamfer distance, that start a trial registration.
pub const CANDIDATES: usize = 16;
/// Trial registrations, the most likely, registered in full and refined.
pub const FINALISTS: usize = 4;

/// SM1 (unnormalized Laplacian) or SM2 (normalized).
#[derive(Clone, Debug)]
pub struct SpectralMatcher {
    name: &'static str,
    kind: LaplacianKind,
    params: SmParams,
}

impl SpectralMatcher {
    /// SM1: the unnormalized graph Laplacian.
    pub fn sm1(params: SmParams) -> Result<Self, MatchError> {
        params.validate()?;
        Ok(Self {
            name: "sm1",
            kind: LaplacianKind::Graph,
            params,
        })
    }

    /// SM2: the normalized graph Laplacian.
    pub fn sm2(params: SmParams) -> Result<Self, MatchError> {
        params.validate()?;
        Ok(Self {
            name: "sm2",
            kind: LaplacianKind::GraphNormalized,
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &SmParams {
        &self.params
    }

    /// The `n x k` embedding of a shape (row-major), scaled as the
    /// parameters say.
    pub fn embedding(&self, shape: &Shape) -> Result<Vec<f64>, MatchError> {
        self.embedding_with(shape, self.params.k)
    }

    /// The eigenbasis of a shape's graph Laplacian with these weights, with
    /// every eigenvector any step needs, computed once per shape (cached).
    fn basis(&self, shape: &Shape) -> Result<Arc<(Eigenbasis, usize)>, MatchError> {
        let k = self.params.k.max(self.params.refine_k);
        let key = format!(
            "spectral-matching/{:?}/{}/{k}",
            self.params.distance,
            self.kind.name()
        );
        shape.cache().get_or_try_insert(&key, || {
            let topo = shape.topology()?;
            let mesh = shape.mesh();
            let w: Vec<f64> = match self.params.distance {
                EdgeDistance::Hops => vec![0.5; topo.edges.len()],
                EdgeDistance::Length => gaussian_edge_weights(mesh, &topo, None)?.0,
            };
            let op = graph_operator(&topo, mesh.n_vertices(), &w, self.kind)?;
            let skip = op.null_space.len();
            let b = eigenbasis(&op, &SpectrumParams::new(k + skip))?;
            Ok::<_, MatchError>((b, skip))
        })
    }

    /// The embedding in `k` dimensions (at most `max(k, refine_k)`, what the
    /// cached basis holds), scaled as the parameters say.
    pub fn embedding_with(&self, shape: &Shape, k: usize) -> Result<Vec<f64>, MatchError> {
        let basis = self.basis(shape)?;
        let (basis, skip) = (&basis.0, basis.1);
        let n = shape.mesh().n_vertices();
        let mut out = vec![0.0; n * k];
        for c in 0..k {
            let col = basis.vectors.col(skip + c);
            let ms = (0..n).map(|i| col[i] * col[i]).sum::<f64>() / n as f64;
            let mut s = 1.0 / ms.sqrt().max(1e-300);
            if self.params.scaling == Scaling::CommuteTime {
                s /= basis.values[skip + c].max(1e-300).sqrt();
            }
            for i in 0..n {
                out[i * k + c] = s * col[i];
            }
        }
        if self.params.scaling == Scaling::CommuteTime {
            // Mean squared norm 1.
            let ms = out.iter().map(|v| v * v).sum::<f64>() / n as f64;
            let s = 1.0 / ms.sqrt().max(1e-300);
            out.iter_mut().for_each(|v| *v *= s);
        }
        if self.params.hypersphere {
            for row in out.chunks_exact_mut(k) {
                let norm = row.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
                row.iter_mut().for_each(|v| *v /= norm);
            }
        }
        Ok(out)
    }
}

impl Matcher for SpectralMatcher {
    fn name(&self) -> &str {
        self.name
    }

    fn density(&self) -> Density {
        Density::Dense
    }

    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        self.embedding(shape).map(|_| ())
    }

    fn correspond(&self, null: &Shape, target: &Shape) -> Result<Correspondence, MatchError> {
        let p = &self.params;
        let k = p.k;
        let x = self.embedding(null)?;
        let y = self.embedding(target)?;
        let a = align::align(&x, &y, k, p.bins);
        // Deterministic farthest-point subsamples (in space) of both shapes.
        let subsample = |shape: &Shape, e: &[f64], count: usize| -> Result<Vec<f64>, MatchError> {
            let n = e.len() / k;
            if n <= count {
                return Ok(e.to_vec());
            }
            let s = farthest_point_sampling(&Euclidean::new(shape.mesh().positions()), count, 0)?;
            Ok(s.samples
                .iter()
                .flat_map(|&v| e[v as usize * k..v as usize * k + k].iter().copied())
                .collect())
        };
        // The densities fix neither the order of near-degenerate eigenvectors
        // nor a sign where the density is symmetric: every order and sign of
        // the first columns is scored on small subsamples, and the best
        // start short registrations, the most likely of which go on.
        let xs = subsample(null, &x, SEARCH_POINTS)?;
        let ys = subsample(target, &y, SEARCH_POINTS)?;
        let searched = k.min(SEARCHED_COLUMNS);
        let mut trials: Vec<(align::Alignment, em::Registration)> =
            align::best_by_chamfer(&xs, &ys, k, searched, &a, CANDIDATES)
                .into_iter()
                .map(|(trial, _)| {
                    let ya = align::apply(&ys, k, &trial);
                    let reg = em::register(&xs, &ya, k, p.neighbors, p.outliers, TRIAL_ITERATIONS);
                    (trial, reg)
                })
                .collect();
        trials.sort_by(|a, b| b.1.log_likelihood.total_cmp(&a.1.log_likelihood));
        trials.truncate(FINALISTS);
        // Each finalist: the EM on a subsample of X's observations (all of
        // Y's centres), then the refinement; the one whose refined
        // embeddings lie closest wins.
        let tree = NearestNeighbors::new(&x, k);
        let assign = |reg: &em::Registration, ya: &[f64]| -> Vec<u32> {
            em::apply(reg, k, ya)
                .chunks_exact(k)
                .map(|c| tree.nearest(c).map_or(0, |(i, _)| i))
                .collect()
        };
        let sub = subsample(null, &x, p.em_points)?;
        let mut best: Option<(Vec<u32>, f64, em::Registration)> = None;
        for (trial, short) in trials {
            let ya = align::apply(&y, k, &trial);
            let reg =
                em::register_from(&sub, &ya, k, p.neighbors, p.outliers, p.iterations, short.r);
            let (map, residual) = self.refine(null, target, assign(&reg, &ya))?;
            if best.as_ref().is_none_or(|b| residual < b.1) {
                best = Some((map, residual, reg));
            }
        }
        let Some((map, residual, reg)) = best else {
            return Err(MatchError::Failed {
                reason: "no alignment of the embeddings to start from".into(),
            });
        };
        Ok(Correspondence::dense(&map)
            .with_diagnostic("alignment_cost", a.cost)
            .with_diagnostic("residual", residual)
            .with_diagnostic("em_iterations", reg.iterations as f64)
            .with_diagnostic("sigma2", reg.sigma2)
            .with_diagnostic("log_likelihood", reg.log_likelihood))
    }
}

impl SpectralMatcher {
    /// Refinement in more dimensions: with the map known, the orthogonal
    /// transform between the larger embeddings is a Procrustes problem
    /// (which also orders and signs the new eigenvectors); each vertex of Y
    /// then moves to its nearest vertex of X, and so on, growing the
    /// dimension step by step up to `refine_k`. Returns the map and its
    /// residual: the symmetric mean squared nearest distance between the
    /// embeddings in the last dimension.
    pub fn refine(
        &self,
        null: &Shape,
        target: &Shape,
        mut map: Vec<u32>,
    ) -> Result<(Vec<u32>, f64), MatchError> {
        let p = &self.params;
        let mut dim = p.k;
        loop {
            let xd = self.embedding_with(null, dim)?;
            let yd = self.embedding_with(target, dim)?;
            let tree = NearestNeighbors::new(&xd, dim);
            let last = dim >= p.refine_k;
            // In `k` dimensions the map is the registration's; it only gives
            // the residual when nothing is refined.
            let rounds = if dim == p.k {
                usize::from(last)
            } else {
                p.refine_rounds
            };
            for round in 0..rounds {
                let r = em::procrustes(&xd, &yd, dim, &map);
                let moved = em::transform(&r, dim, &yd);
                let nearest = tree.nearest_batch(&moved);
                if last && round + 1 == rounds {
                    let mean = |d: &[(u32, f64)]| {
                        d.iter().map(|&(_, d2)| d2).sum::<f64>() / d.len().max(1) as f64
                    };
                    let back = NearestNeighbors::new(&moved, dim).nearest_batch(&xd);
                    let residual = mean(&nearest) + mean(&back);
                    if dim > p.k {
                        map = nearest.into_iter().map(|(i, _)| i).collect();
                    }
                    return Ok((map, residual));
                }
                map = nearest.into_iter().map(|(i, _)| i).collect();
            }
            dim = (dim + p.refine_step).min(p.refine_k);
        }
    }
}
