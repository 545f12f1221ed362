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
//!    between small subsamples of the two embeddings ([`chamfer`], by
//!    branch and bound on lower bounds from the first coordinates), and the
//!    best [`SmParams::candidates`] start a short registration each.
//! 3. Registration ([`em`]): EM with subsampled vertices of X as observations
//!    and those of Y, aligned, as Gaussian centres plus a uniform outlier
//!    cluster, for an orthogonal transform. Every short registration is
//!    screened ([`SmParams::screening`]): refined a first step, to
//!    `screening_k` dimensions, from part of Y's subsample against X's
//!    subsample (first on fewer of Y's points, `prescreen_points`, when
//!    there are more than `prescreened` registrations, the `prescreened`
//!    best going on). The `finalists` whose screening leaves the smallest
//!    residual (without screening, the most likely), and the best of an
//!    eigenvector order none of them has
//!    ([`SmParams::new_order_finalist`]), are registered on more points
//!    and refined against every vertex of X; the smallest residual wins
//!    (with [`SmParams::compare_k`], compared at that dimension, the
//!    winner alone refined further).
//! 4. Refinement and output ([`Refinement`]): the subsample of Y matched to
//!    the vertices of X nearest to its registered embedding (a kd-tree
//!    query), then the embedding grown to `refine_k` dimensions, the
//!    orthogonal transform re-estimated from the map by Procrustes and the
//!    map re-assigned at each step (by default each nearest vertex found
//!    by a search over X's mesh from the previous answer,
//!    [`NearestSearch`], of breadth [`SmParams::refine_breadth`]); finally
//!    every vertex of Y assigned, the transform estimated once more from
//!    that whole map and every vertex assigned again: a dense map.
//!
//! With [`SmParams::cut_handles`] (off by default: not the paper's), a
//! target with more handles than its null is first cut down to the null's
//! genus ([`mesh_core::handles`]) and matched as steps 1-4 say; its
//! vertices stay as they are.
//!
//! Cost: the eigenvectors (shift-invert Lanczos, cached per shape), `O(k^2 B)`
//! for the densities, at most `5! 2^5 S log S` for the Chamfer search on `S`
//! points, `O(I N' m log M')` for `I` EM iterations of `N'` observations with
//! `m` neighbours each among `M'` subsampled centres, the refinement's
//! nearest-neighbour queries from `M'` points of Y (against all of X for
//! the finalists; for every candidate's screening, `prescreen_points`, then
//! for the `prescreened` `screening_points`, against X's subsample), and
//! for the two assignments of every vertex of Y `O(M b refine_k)` by the
//! search of breadth `b` over X's mesh (`O(M log N)` queries by kd-tree,
//! each slower with the dimension).
//! Memory `O((N + M) refine_k)`.

pub mod align;
pub mod chamfer;
pub mod em;
mod embedding;
pub mod params;
mod refine;

pub use params::{EdgeDistance, NearestSearch, Scaling, SmParams};
pub use refine::{Refined, Refinement};

use embedding::ScaledColumns;
use mesh_core::Eigenbasis;
use mesh_core::handles::matched_without_extra_handles;
use mesh_core::sampling::{Euclidean, TIE_MARGIN, farthest_point_sampling_within};
use mesh_core::spectral::laplacian::{gaussian_edge_weights, graph_operator};
use mesh_core::spectral::spectrum::{SpectrumParams, eigenbasis_until};
use mesh_core::{CacheKey, Correspondence, Density, LaplacianKind, MatchError, Matcher, Shape};
use std::sync::Arc;

/// Points of each shape's subsample on which alignments are scored.
const SEARCH_POINTS: usize = 200;
/// EM iterations of each candidate alignment's trial registration.
const TRIAL_ITERATIONS: usize = 20;
/// Columns whose every order and sign is searched (`5! 2^5` alignments);
/// later columns keep the densities' choice.
const SEARCHED_COLUMNS: usize = 5;
/// The default of [`SmParams::candidates`].
pub const CANDIDATES: usize = 32;

/// Points of each shape's farthest-point subsample on which the finalists
/// are registered and refined (and of which the first `em_points` of X are
/// the EM's observations).
pub const SAMPLE_POINTS: usize = 2000;

/// A shape's deterministic farthest-point subsample in space (every vertex
/// if it has fewer), cached: each null's serves all its pairs.
pub fn samples(shape: &Shape) -> Result<Arc<Vec<u32>>, MatchError> {
    shape.cached(SamplesKey(SAMPLE_POINTS), |&SamplesKey(points)| {
        let pts = shape.mesh().positions();
        if pts.len() <= points {
            return Ok((0..pts.len() as u32).collect());
        }
        Ok(farthest_point_sampling_within(&Euclidean::new(pts), points, 0, TIE_MARGIN)?.samples)
    })
}

/// The cache key of a shape's spatial subsample: its size.
#[derive(Debug, Hash, PartialEq, Eq)]
struct SamplesKey(usize);

impl CacheKey for SamplesKey {
    type Value = Vec<u32>;
}

/// The cache key of a shape's graph eigenbasis: what the graph's weights,
/// its Laplacian and the number of eigenvectors depend on.
#[derive(Debug, Hash, PartialEq, Eq)]
struct BasisKey {
    distance: EdgeDistance,
    kind: LaplacianKind,
    k: usize,
}

impl CacheKey for BasisKey {
    /// The basis and how many null vectors lead it.
    type Value = (Eigenbasis, usize);
}

/// The rows `idx` of the row-major `n x dim` embedding `e`.
fn rows_of(e: &[f64], dim: usize, idx: &[u32]) -> Vec<f64> {
    idx.iter()
        .flat_map(|&v| e[v as usize * dim..v as usize * dim + dim].iter().copied())
        .collect()
}

/// The transform of Y's own embedding that an alignment followed by the
/// registration's `r` amounts to: `R A` with `A` the alignment's signed
/// permutation (row-major `k x k`).
fn compose(r: &[f64], a: &align::Alignment, k: usize) -> Vec<f64> {
    // (R A)[i][j] = R[i][perm[j]] * sign[j], as A moves column j to perm[j].
    let mut out = vec![0.0; k * k];
    for i in 0..k {
        for j in 0..k {
            out[i * k + j] = r[i * k + a.perm[j]] * a.sign[j];
        }
    }
    out
}

/// A trial: an alignment of the embeddings and its short registration.
type Trial = (align::Alignment, em::Registration);

/// `trials` ordered by the residual of their screening on the first
/// `points` of Y's subsample, the smallest first.
fn screened(
    refinement: &Refinement,
    trials: Vec<Trial>,
    k: usize,
    points: usize,
    cancel: &mesh_core::Cancel,
) -> Result<Vec<Trial>, MatchError> {
    let mut scored: Vec<(f64, Trial)> = trials
        .into_iter()
        .map(|(trial, reg)| {
            cancel.check()?;
            let refined = refinement.screen(compose(&reg.r, &trial, k), points)?;
            Ok((refined.residual, (trial, reg)))
        })
        .collect::<Result<_, MatchError>>()?;
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(scored.into_iter().map(|(_, t)| t).collect())
}

/// With `trials` ordered best first and the first `count` the finalists,
/// the best trial of an eigenvector order that none of them has moved to
/// place `count`, as one finalist more; returns how many finalists there
/// are. The trials of one order differ by signs, and their refinements
/// often end at one map.
fn with_new_order_finalist(trials: &mut Vec<Trial>, count: usize) -> usize {
    let count = count.min(trials.len());
    let orders: Vec<&[usize]> = trials[..count]
        .iter()
        .map(|t| t.0.perm.as_slice())
        .collect();
    let Some(at) = trials[count..]
        .iter()
        .position(|t| !orders.contains(&t.0.perm.as_slice()))
    else {
        return count;
    };
    let trial = trials.remove(count + at);
    trials.insert(count, trial);
    count + 1
}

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
        self.basis_until(shape, &mesh_core::Cancel::never())
    }

    /// [`basis`](Self::basis), stopped once `cancel` says so (nothing is
    /// cached then).
    fn basis_until(
        &self,
        shape: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Arc<(Eigenbasis, usize)>, MatchError> {
        let key = BasisKey {
            distance: self.params.distance,
            kind: self.kind,
            k: self.params.k.max(self.params.refine_k),
        };
        shape.cached(key, |key| {
            let topo = shape.topology()?;
            let mesh = shape.mesh();
            let w: Vec<f64> = match key.distance {
                EdgeDistance::Hops => vec![0.5; topo.edges.len()],
                EdgeDistance::Length => gaussian_edge_weights(mesh, &topo, None)?.0,
            };
            let op = graph_operator(&topo, mesh.n_vertices(), &w, key.kind)?;
            let skip = op.null_space.len();
            let b = eigenbasis_until(&op, &SpectrumParams::new(key.k + skip), cancel)?;
            Ok::<_, MatchError>((b, skip))
        })
    }

    /// The embedding in `k` dimensions (at most `max(k, refine_k)`, what the
    /// cached basis holds), scaled as the parameters say.
    pub fn embedding_with(&self, shape: &Shape, k: usize) -> Result<Vec<f64>, MatchError> {
        Ok(self.scaled_columns(shape, k)?.embedding(k, None))
    }

    /// The first `columns` scaled eigenvectors of a shape, from which its
    /// embedding in up to `columns` dimensions is taken.
    fn scaled_columns(&self, shape: &Shape, columns: usize) -> Result<ScaledColumns, MatchError> {
        let basis = self.basis(shape)?;
        Ok(ScaledColumns::new(
            &basis.0,
            basis.1,
            columns,
            self.params.scaling,
            self.params.hypersphere,
        ))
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

    fn correspond(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        if self.params.cut_handles
            && let Some(out) = matched_without_extra_handles(null, target, |cut_y| {
                self.correspond_once(null, cut_y, cancel)
            })?
        {
            return Ok(out);
        }
        self.correspond_once(null, target, cancel)
    }
}

impl SpectralMatcher {
    /// Steps 1-4 on the pair as given.
    fn correspond_once(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        let p = &self.params;
        let k = p.k;
        // The bases cached first, so that Y's eigensolver stops with the run.
        self.basis_until(null, cancel)?;
        self.basis_until(target, cancel)?;
        let x = self.embedding(null)?;
        let y = self.embedding(target)?;
        let a = align::align(&x, &y, k, p.bins);
        // Deterministic farthest-point subsamples (in space) of both shapes.
        let (ix, iy) = (samples(null)?, samples(target)?);
        let rows = |e: &[f64], dim: usize, idx: &[u32], count: usize| {
            rows_of(e, dim, &idx[..idx.len().min(count)])
        };
        // The densities fix neither the order of near-degenerate eigenvectors
        // nor a sign where the density is symmetric: every order and sign of
        // the first columns is scored on small subsamples, and the best
        // start short registrations.
        let xs = rows(&x, k, &ix, SEARCH_POINTS);
        let ys = rows(&y, k, &iy, SEARCH_POINTS);
        let searched = k.min(SEARCHED_COLUMNS);
        let em_steps = |iterations| em::Em {
            neighbors: p.neighbors,
            outliers: p.outliers,
            iterations,
        };
        let mut trials: Vec<Trial> =
            chamfer::best_by_chamfer(&xs, &ys, k, searched, &a, p.candidates)
                .into_iter()
                .map(|(trial, _)| {
                    cancel.check()?;
                    let ya = align::apply(&ys, k, &trial);
                    let reg = em_steps(TRIAL_ITERATIONS).register(&xs, &ya, k, cancel)?;
                    Ok((trial, reg))
                })
                .collect::<Result<_, MatchError>>()?;
        let refinement = Refinement::new(self, null, target, &ix, &iy)?.until(cancel);
        if p.screening {
            // Every trial refined a first step on the subsamples, the
            // smallest residuals going on: a short registration's
            // likelihood says little about where its refinement ends.
            if trials.len() > p.prescreened {
                trials = screened(&refinement, trials, k, p.prescreen_points, cancel)?;
                trials.truncate(p.prescreened);
            }
            trials = screened(&refinement, trials, k, p.screening_points, cancel)?;
        } else {
            trials.sort_by(|a, b| b.1.log_likelihood.total_cmp(&a.1.log_likelihood));
        }
        cancel.check()?;
        let finalists = if p.new_order_finalist {
            with_new_order_finalist(&mut trials, p.finalists)
        } else {
            p.finalists
        };
        trials.truncate(finalists);
        // Each finalist: the EM of `em_points` of X's points as observations
        // and the subsample of Y as centres, then the refinement against
        // every vertex of X; the smallest residual wins.
        let compare_k = p.compare_k.unwrap_or(p.refine_k);
        let observations = rows(&x, k, &ix, p.em_points);
        let centres = rows(&y, k, &iy, SAMPLE_POINTS);
        let mut best: Option<(Refined, em::Registration)> = None;
        for (trial, short) in trials {
            cancel.check()?;
            let ya = align::apply(&centres, k, &trial);
            let reg =
                em_steps(p.iterations).register_from(&observations, &ya, k, short.r, cancel)?;
            let refined = refinement.run_to(compose(&reg.r, &trial, k), compare_k)?;
            if best
                .as_ref()
                .is_none_or(|b| refined.residual < b.0.residual)
            {
                best = Some((refined, reg));
            }
        }
        let Some((refined, reg)) = best else {
            return Err(MatchError::NoCandidate {
                what: "alignment of the embeddings",
            });
        };
        let refined = if compare_k < p.refine_k {
            refinement.continue_past(refined, compare_k)?
        } else {
            refined
        };
        let map = refinement.assign(&refined);
        Ok(Correspondence::dense(&map)
            .with_diagnostic("alignment_cost", a.cost)
            .with_diagnostic("residual", refined.residual)
            .with_diagnostic("em_iterations", reg.iterations as f64)
            .with_diagnostic("sigma2", reg.sigma2)
            .with_diagnostic("log_likelihood", reg.log_likelihood))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trial of eigenvector order `perm`, told apart by `tag` (its
    /// log-likelihood).
    fn trial(perm: [usize; 3], tag: f64) -> Trial {
        let alignment = align::Alignment {
            perm: perm.to_vec(),
            sign: vec![1.0; 3],
            ambiguous: vec![false; 3],
            cost: 0.0,
        };
        let registration = em::Registration {
            r: vec![0.0; 9],
            sigma2: 1.0,
            iterations: 1,
            log_likelihood: tag,
        };
        (alignment, registration)
    }

    fn tags(trials: &[Trial]) -> Vec<f64> {
        trials.iter().map(|t| t.1.log_likelihood).collect()
    }

    #[test]
    fn the_best_trial_of_a_new_order_is_one_finalist_more() {
        let (a, b, c) = ([0, 1, 2], [1, 0, 2], [2, 1, 0]);
        let mut trials = vec![
            trial(a, 0.0),
            trial(a, 1.0),
            trial(a, 2.0),
            trial(b, 3.0),
            trial(c, 4.0),
        ];
        assert_eq!(with_new_order_finalist(&mut trials, 2), 3);
        assert_eq!(tags(&trials), [0.0, 1.0, 3.0, 2.0, 4.0]);
        // The finalists already hold two orders: c is the new one.
        let mut trials = vec![trial(a, 0.0), trial(b, 1.0), trial(a, 2.0), trial(c, 3.0)];
        assert_eq!(with_new_order_finalist(&mut trials, 2), 3);
        assert_eq!(tags(&trials), [0.0, 1.0, 3.0, 2.0]);
        // One order only, or too few trials: no finalist more.
        let mut one_order = vec![trial(a, 0.0), trial(a, 1.0), trial(a, 2.0)];
        assert_eq!(with_new_order_finalist(&mut one_order, 2), 2);
        assert_eq!(tags(&one_order), [0.0, 1.0, 2.0]);
        let mut few = vec![trial(a, 0.0)];
        assert_eq!(with_new_order_finalist(&mut few, 2), 1);
    }
}
