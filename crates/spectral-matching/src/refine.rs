//! Step 4, the refinement in more dimensions and the dense output.

use crate::{NearestSearch, SpectralMatcher, em, rows_of};
use mesh_core::descent::Descent;
use mesh_core::knn::NearestNeighbors;
use mesh_core::{Cancel, MatchError, Shape, Topology};
use std::sync::Arc;

/// The refinement in more dimensions, prepared once per pair: for each
/// dimension from `k` to `refine_k` (by `refine_step`), X's whole embedding
/// (with its kd-tree, unless the nearest vertices are found by descent) and
/// the embeddings of both subsamples.
pub struct Refinement {
    stages: Vec<Stage>,
    /// Y's whole embedding in the last dimension.
    target: Vec<f64>,
    rounds: usize,
    /// The vertices of X's subsample.
    x_ids: Vec<u32>,
    /// The last dimension of [`Refinement::screen`].
    screening_k: usize,
    /// With [`NearestSearch::Descent`], what the searches need.
    descent: Option<Seeding>,
    /// Checked at each round: a stopped run leaves the refinement.
    cancel: Cancel,
}

/// The nearest vertices of X found by a search over X's mesh
/// ([`mesh_core::descent`]) from the previous answers: a query of the
/// refinement from its answer in the previous round, a vertex of Y in the
/// assignment from the answer of its subsample point.
struct Seeding {
    null: Arc<Topology>,
    /// The assignment's breadth.
    breadth: usize,
    /// The refinement rounds' breadth.
    refine_breadth: usize,
    /// For each vertex of Y, its nearest point of Y's subsample along Y's
    /// edges (a position in the subsample).
    cell_of: Vec<u32>,
}

/// For each vertex of `target`, the position in `samples` of its nearest
/// sample in edges (a breadth-first search from all of them at once); a
/// vertex no sample reaches, the sample nearest in space.
fn cells(target: &Shape, samples: &[u32]) -> Result<Vec<u32>, MatchError> {
    let topology = target.topology()?;
    let n = target.mesh().n_vertices();
    let mut cell_of = vec![u32::MAX; n];
    let mut queue = std::collections::VecDeque::with_capacity(n);
    for (c, &v) in samples.iter().enumerate() {
        if cell_of[v as usize] == u32::MAX {
            cell_of[v as usize] = c as u32;
            queue.push_back(v);
        }
    }
    while let Some(v) = queue.pop_front() {
        for &w in topology.vertex_neighbors.row(v as usize) {
            if cell_of[w as usize] == u32::MAX {
                cell_of[w as usize] = cell_of[v as usize];
                queue.push_back(w);
            }
        }
    }
    if cell_of.contains(&u32::MAX) {
        let positions = target.mesh().positions();
        let at: Vec<[f64; 3]> = samples.iter().map(|&v| positions[v as usize]).collect();
        let tree = NearestNeighbors::from_points3(&at);
        for (v, c) in cell_of.iter_mut().enumerate() {
            if *c == u32::MAX {
                *c = tree.nearest(&positions[v]).map_or(0, |(s, _)| s);
            }
        }
    }
    Ok(cell_of)
}

/// Which search asks for nearest vertices: each has its own descent
/// breadth.
#[derive(Clone, Copy, Debug)]
enum Asker {
    /// A refinement round, from the answers of the round before.
    Round,
    /// The assignment of every vertex of Y, from its cell's answer.
    Assignment,
}

/// A refined registration.
#[derive(Clone, Debug)]
pub struct Refined {
    /// The transform in the last dimension (row-major).
    pub r: Vec<f64>,
    /// The symmetric mean squared nearest distance between the subsamples.
    pub residual: f64,
    /// The vertex of X nearest to each query point of Y's subsample under
    /// `r`.
    pub nearest: Vec<u32>,
}

struct Stage {
    dim: usize,
    x: Vec<f64>,
    /// Over `x`: in every stage, or only in the first with descent.
    tree: Option<NearestNeighbors>,
    x_sub: Vec<f64>,
    y_sub: Vec<f64>,
    /// Over `x_sub`, when the parameters ask for screening up to this
    /// stage's dimension.
    sub_tree: Option<NearestNeighbors>,
}

impl Stage {
    /// The first `points` rows of Y's subsample (all of them if fewer).
    fn y_queries(&self, points: usize) -> &[f64] {
        let rows = (self.y_sub.len() / self.dim).min(points);
        &self.y_sub[..rows * self.dim]
    }

    /// The nearest vertex of X to each of `queries` by the kd-tree (built
    /// here if this stage has none).
    fn nearest_by_tree(&self, queries: &[f64]) -> Vec<(u32, f64)> {
        match &self.tree {
            Some(tree) => tree.nearest_batch(queries),
            None => NearestNeighbors::new(&self.x, self.dim).nearest_batch(queries),
        }
    }
}

impl Refinement {
    /// The stages of `sm`'s refinement from `null` to `target`, on the
    /// subsamples `ix` of X and `iy` of Y.
    pub fn new(
        sm: &SpectralMatcher,
        null: &Shape,
        target: &Shape,
        ix: &[u32],
        iy: &[u32],
    ) -> Result<Self, MatchError> {
        let p = sm.params();
        let mut dims = vec![p.k];
        while dims[dims.len() - 1] < p.refine_k {
            dims.push((dims[dims.len() - 1] + p.refine_step).min(p.refine_k));
        }
        let last_dim = dims[dims.len() - 1];
        let x_columns = sm.scaled_columns(null, last_dim)?;
        let y_columns = sm.scaled_columns(target, last_dim)?;
        let stages = dims
            .iter()
            .enumerate()
            .map(|(s, &dim)| {
                let x = x_columns.embedding(dim, None);
                let x_sub = rows_of(&x, dim, ix);
                Stage {
                    dim,
                    tree: (s == 0 || p.search == NearestSearch::KdTree)
                        .then(|| NearestNeighbors::new(&x, dim)),
                    sub_tree: (p.screening && dim <= p.screening_k)
                        .then(|| NearestNeighbors::new(&x_sub, dim)),
                    x_sub,
                    // Y's whole embedding only in the last stage.
                    y_sub: y_columns.embedding(dim, Some(iy)),
                    x,
                }
            })
            .collect();
        let target_last = y_columns.embedding(last_dim, None);
        let descent = match p.search {
            NearestSearch::Descent(breadth) => Some(Seeding {
                null: null.topology()?,
                breadth,
                refine_breadth: p.refine_breadth,
                cell_of: cells(target, iy)?,
            }),
            NearestSearch::KdTree => None,
        };
        Ok(Self {
            stages,
            target: target_last,
            rounds: p.refine_rounds,
            x_ids: ix.to_vec(),
            screening_k: p.screening_k,
            descent,
            cancel: Cancel::never(),
        })
    }

    /// This refinement, stopped with [`MatchError::Stopped`] once `cancel`
    /// says so.
    pub fn until(mut self, cancel: &Cancel) -> Self {
        self.cancel = cancel.clone();
        self
    }

    /// Starting from the orthogonal transform `r` in `k` dimensions, each
    /// point of Y's subsample goes to its nearest vertex of X; with that map
    /// the transform between the next, larger embeddings is a Procrustes
    /// problem (which also orders and signs the new eigenvectors), and so on
    /// up to `refine_k`. Returns the last transform and its residual (the
    /// symmetric mean squared nearest distance between the subsamples).
    pub fn run(&self, r: Vec<f64>) -> Result<Refined, MatchError> {
        self.refine(r, 0, usize::MAX, None, None)
    }

    /// [`Refinement::run`] through the stages up to dimension `dim` only.
    pub fn run_to(&self, r: Vec<f64>, dim: usize) -> Result<Refined, MatchError> {
        self.refine(r, 0, dim, None, None)
    }

    /// [`Refinement::run`] on from the last stage of at most `dim`
    /// dimensions, where `refined` was found.
    pub fn continue_past(&self, refined: Refined, dim: usize) -> Result<Refined, MatchError> {
        let from = self.stages.iter().rposition(|s| s.dim <= dim).unwrap_or(0);
        self.refine(refined.r, from, usize::MAX, None, Some(&refined.nearest))
    }

    /// [`Refinement::run`] cut short to screen a trial registration: the
    /// first `points` of Y's subsample searched among X's subsample
    /// instead of all its vertices, up to dimension `screening_k` (against
    /// all of X unless the parameters ask for screening, which builds the
    /// subsample's trees).
    pub fn screen(&self, r: Vec<f64>, points: usize) -> Result<Refined, MatchError> {
        self.refine(r, 0, self.screening_k, Some(points), None)
    }

    /// The nearest vertex of X to each of `queries` in `stage`: by descent
    /// from `seeds` where there are seeds and the parameters ask for
    /// descent (of the breadth the asker's search has), by the kd-tree
    /// otherwise.
    fn nearest_in(
        &self,
        stage: &Stage,
        queries: &[f64],
        seeds: Option<&[u32]>,
        asker: Asker,
    ) -> Vec<(u32, f64)> {
        let search = self.descent.as_ref().and_then(|d| {
            let breadth = match asker {
                Asker::Round => d.refine_breadth,
                Asker::Assignment => d.breadth,
            };
            Descent::new(&stage.x, stage.dim, &d.null.vertex_neighbors, breadth)
        });
        match (search, seeds) {
            (Some(search), Some(seeds)) => search.nearest_batch(queries, seeds),
            _ => stage.nearest_by_tree(queries),
        }
    }

    /// The refinement from stage `first` (whose transform `r` is, with the
    /// answers `seeds` if known) through the stages up to dimension
    /// `last_dim`; when screening, from the first `screening` points of
    /// Y's subsample against X's subsample.
    fn refine(
        &self,
        mut r: Vec<f64>,
        first: usize,
        last_dim: usize,
        screening: Option<usize>,
        seeds: Option<&[u32]>,
    ) -> Result<Refined, MatchError> {
        let points = screening.unwrap_or(usize::MAX);
        let nearest_of = |stage: &Stage, r: &[f64], seeds: Option<&[u32]>| -> Vec<(u32, f64)> {
            let moved = em::transform(r, stage.dim, stage.y_queries(points));
            let Some(sub_tree) = stage.sub_tree.as_ref().filter(|_| screening.is_some()) else {
                return self.nearest_in(stage, &moved, seeds, Asker::Round);
            };
            let mut found = sub_tree.nearest_batch(&moved);
            for f in &mut found {
                f.0 = self.x_ids[f.0 as usize];
            }
            found
        };
        let ids = |found: &[(u32, f64)]| -> Vec<u32> { found.iter().map(|&(i, _)| i).collect() };
        let mut nearest = nearest_of(&self.stages[first], &r, seeds);
        let mut last = &self.stages[first];
        for stage in self.stages[first + 1..]
            .iter()
            .take_while(|s| s.dim <= last_dim)
        {
            last = stage;
            for _ in 0..self.rounds {
                self.cancel.check()?;
                let map = ids(&nearest);
                r = em::procrustes(&stage.x, stage.y_queries(points), stage.dim, &map);
                nearest = nearest_of(stage, &r, Some(&map));
            }
        }
        let mean =
            |d: &[(u32, f64)]| d.iter().map(|&(_, d2)| d2).sum::<f64>() / d.len().max(1) as f64;
        let moved = em::transform(&r, last.dim, last.y_queries(points));
        let back = NearestNeighbors::new(&moved, last.dim).nearest_batch(&last.x_sub);
        Ok(Refined {
            residual: mean(&nearest) + mean(&back),
            nearest: ids(&nearest),
            r,
        })
    }

    /// Every vertex of Y to the nearest vertex of X under the last
    /// dimension's transform (`refined`'s), then the transform estimated
    /// again from that whole map and every vertex assigned again (the
    /// subsamples' pairs are near, not exact, where the two samplings
    /// differ). With descent, each vertex's first search starts from its
    /// subsample point's answer in `refined`, its second from its first
    /// answer.
    pub fn assign(&self, refined: &Refined) -> Vec<u32> {
        let last = &self.stages[self.stages.len() - 1];
        let seeds: Option<Vec<u32>> = self.descent.as_ref().map(|d| {
            d.cell_of
                .iter()
                .map(|&c| refined.nearest.get(c as usize).copied().unwrap_or(0))
                .collect()
        });
        let nearest = |r: &[f64], seeds: Option<&[u32]>| -> Vec<u32> {
            self.nearest_in(
                last,
                &em::transform(r, last.dim, &self.target),
                seeds,
                Asker::Assignment,
            )
            .into_iter()
            .map(|(i, _)| i)
            .collect()
        };
        let map = nearest(&refined.r, seeds.as_deref());
        let r = em::procrustes(&last.x, &self.target, last.dim, &map);
        nearest(&r, self.descent.as_ref().map(|_| map.as_slice()))
    }
}
