//! Parameters of SM1 and SM2.

use mesh_core::MatchError;

/// The distance between adjacent vertices that the Gaussian edge weights
/// `w = exp(-d^2 / sigma^2)` are taken of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EdgeDistance {
    /// Shortest-path distance in edges: 1 for every edge, so with
    /// `sigma^2 = 1 / ln 2` every weight is exactly 0.5 (the default).
    Hops,
    /// Euclidean edge length, `sigma` = median edge / `sqrt(ln 2)` (median
    /// weight 0.5).
    Length,
}

/// How the eigenvectors are scaled into the embedding's coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scaling {
    /// Every eigenvector at unit mean square: each dimension weighs the same.
    Unit,
    /// The commute-time embedding (Qiu and Hancock 2007; Sharma, Horaud and
    /// Mateus): eigenvector `i` scaled by `1 / sqrt(lambda_i)`, so the
    /// smooth, stable eigenvectors weigh most, then the whole embedding scaled
    /// to unit mean squared norm, so that two samplings of a shape (whose
    /// graph eigenvalues differ by the density) compare (the default).
    CommuteTime,
}

/// How the refinement's and the assignment's nearest vertices are found
/// (in a methods file `search = "kd-tree"` or `search = { descent = 16 }`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NearestSearch {
    /// Exactly, by kd-tree ([`mesh_core::knn`]), whose cost grows with the
    /// dimension and the size of X.
    KdTree,
    /// Past the refinement's first stage, by a best-first search of this
    /// breadth over X's mesh from the previous answers
    /// ([`mesh_core::descent`]): each query of a refinement round from its
    /// answer in the round before, each vertex of Y in the assignment from
    /// its subsample cell's answer. Breadth 16 chose as the kd-tree did on
    /// the default dataset but left the real horse's isometry pairs at
    /// 0.06-0.09; 64 brings them to 0.00 as the kd-tree does
    /// (docs/results.md), at a cost that does not grow with the dimension
    /// (docs/performance.md).
    Descent(usize),
}

/// Parameters, with the defaults used in the benchmark.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SmParams {
    /// What the Gaussian weights measure (default [`EdgeDistance::Hops`]: the
    /// SHREC'10 isometry meshes stretch a tenth of their edges by more than
    /// 30% against the null, and length-based weights carry that into the
    /// spectrum; see docs/results.md).
    pub distance: EdgeDistance,
    /// Dimension `k` of the embedding: the eigenvectors after the constant one.
    /// Default 5: the lowest eigenvectors of a body are its large-scale
    /// "limb" functions, stable under pose and noise; higher ones come in
    /// near-degenerate groups whose order and mixing change between shapes,
    /// which no per-vector alignment can undo (Mateus et al. use 5 too).
    pub k: usize,
    /// How the eigenvectors are scaled (default [`Scaling::CommuteTime`]).
    pub scaling: Scaling,
    /// Each point of the embedding projected onto the unit hypersphere
    /// (Sharma, Horaud and Mateus; default true: what makes two samplings,
    /// and two graphs that differ by a few edges, compare).
    pub hypersphere: bool,
    /// Points of the grid on which each eigenvector's value density is
    /// estimated (default 64, over 4 standard deviations either side).
    pub bins: usize,
    /// Alignments, the best by Chamfer distance, that start a trial
    /// registration (default [`crate::CANDIDATES`], 32: on the
    /// reconstruction's david sampling 2 all of the best 16 start far
    /// from the truth, and 32 take it from 41.6 to 6.5; docs/results.md,
    /// "Twice the trial registrations").
    pub candidates: usize,
    /// EM iterations at most of each finalist's registration (default 60).
    pub iterations: usize,
    /// Clusters kept per observation in the E-step (default 8): the
    /// responsibilities are truncated to the nearest centres, so memory is
    /// `O(N k)`, never `N x M`.
    pub neighbors: usize,
    /// Weight of the uniform outlier cluster, in `[0, 1)` (default 0.05).
    pub outliers: f64,
    /// Observations used by the EM (a deterministic farthest-point subsample
    /// of X, default 1000, at most [`crate::SAMPLE_POINTS`]); the final
    /// assignment uses every vertex.
    pub em_points: usize,
    /// Dimension the map is refined up to after the registration (default
    /// 48: the true correspondence's own registration error falls with it,
    /// to a tenth of its 16-dimensional value on the default dataset's
    /// micro holes, docs/results.md; `k` for none).
    pub refine_k: usize,
    /// Dimensions added per refinement step (default 3).
    pub refine_step: usize,
    /// Procrustes and nearest-neighbour rounds per step (default 2).
    pub refine_rounds: usize,
    /// Choose the finalists by refining every trial registration against
    /// X's subsample and keeping the smallest residuals, instead of by the
    /// trials' likelihood (default true; what it does is in
    /// docs/results.md).
    pub screening: bool,
    /// Dimension up to which the screening refines each trial (default 11:
    /// the refinement's first two steps beyond `k`, which choose as the
    /// whole refinement does on the default dataset at two thirds of its
    /// cost; stopping after one step chose head-tail exchanges on the
    /// quadruped's holes, docs/results.md).
    pub screening_k: usize,
    /// Points of Y's subsample whose nearest points the screening searches
    /// (the first of its farthest-point order; default all of it, 2000).
    pub screening_points: usize,
    /// Trials that go on to the screening on `screening_points` points
    /// (default 8): when there are more, every trial is first screened on
    /// the first `prescreen_points` of Y's subsample and the `prescreened`
    /// smallest residuals go on. With 32 trials, 8 prescreened on 500
    /// points chose as screening all 32 on every point did, on all 135
    /// default pairs, at half to two thirds of the screening's cost
    /// (docs/results.md, "Twice the trial registrations, prescreened, with
    /// a finalist of a new order").
    pub prescreened: usize,
    /// Points of Y's subsample the prescreening searches the nearest
    /// points of (default 500, the first of its farthest-point order).
    pub prescreen_points: usize,
    /// Trial registrations, the best screened (or without screening the
    /// most likely), registered in full and refined against every vertex
    /// of X, the smallest residual winning (default 2: one was as good on
    /// the default dataset but chose front-back exchanges on three of the
    /// reconstruction's david pairs, docs/results.md; SM before the
    /// screening is `screening = false, finalists = 4, candidates = 16,
    /// new_order_finalist = false`).
    pub finalists: usize,
    /// One finalist more: the best trial of an eigenvector order that
    /// none of the `finalists` has, if there is one (default true). With
    /// 32 trials the reconstruction's david sampling 2 goes from 41.6 to
    /// 6.7 (SM1); the two best screened trials alone, one order's signs,
    /// exchanged david's topology 2 (16.8 -> 95.9), and the two best of
    /// distinct orders exchanged its shot noise 2, 4 and 5
    /// (docs/results.md, "Twice the trial registrations, prescreened, with
    /// a finalist of a new order").
    pub new_order_finalist: bool,
    /// Dimension up to which every finalist is refined before they are
    /// compared; the winner alone is then refined on to `refine_k`
    /// (default `None`: all of them to `refine_k`). Below `refine_k` it
    /// saves the losers' largest searches, but compared at 17 SM1 chose a
    /// front-back exchange on the reconstruction's david micro holes 4
    /// (docs/results.md, "The finalists compared in 48 dimensions").
    pub compare_k: Option<usize>,
    /// How the refinement and the assignment find the nearest vertices of
    /// X (default [`NearestSearch::Descent`] of breadth 64).
    pub search: NearestSearch,
    /// With [`NearestSearch::Descent`], the breadth of the refinement
    /// rounds' searches, each from its query's answer in the round before
    /// (default 16: a round moves its queries little, so a narrower front
    /// than the assignment's finds the same answers, in about a tenth less
    /// time a run on the default creatures; 8 left the real dog's isometry
    /// 1 at 0.03, docs/results.md, "The refinement's searches narrowed,
    /// the finalists compared at 48"). The assignment of every vertex
    /// keeps `search`'s breadth.
    pub refine_breadth: usize,
    /// Handles of Y that X does not have (a weld's tubes: rings of a few
    /// faces that do not split Y, [`mesh_core::handles::extra_handles`])
    /// cut before Y's graph is built (default off: not a step of the
    /// paper's method; what it does is in docs/results.md).
    pub cut_handles: bool,
}

impl Default for SmParams {
    fn default() -> Self {
        Self {
            distance: EdgeDistance::Hops,
            k: 5,
            scaling: Scaling::CommuteTime,
            hypersphere: true,
            bins: 64,
            candidates: crate::CANDIDATES,
            iterations: 60,
            neighbors: 8,
            outliers: 0.05,
            em_points: 1000,
            refine_k: 48,
            refine_step: 3,
            refine_rounds: 2,
            screening: true,
            screening_k: 11,
            screening_points: crate::SAMPLE_POINTS,
            prescreened: 8,
            prescreen_points: 500,
            finalists: 2,
            new_order_finalist: true,
            compare_k: None,
            search: NearestSearch::Descent(64),
            refine_breadth: 16,
            cut_handles: false,
        }
    }
}

impl SmParams {
    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), MatchError> {
        MatchError::check_range("k", self.k, 1..=64)?;
        if self.bins < 8 {
            return MatchError::invalid_parameter("bins", format!("at least 8, got {}", self.bins));
        }
        if self.iterations == 0 {
            return MatchError::invalid_parameter("iterations", "at least 1".into());
        }
        if self.neighbors == 0 {
            return MatchError::invalid_parameter("neighbors", "at least 1".into());
        }
        if !(0.0..1.0).contains(&self.outliers) {
            return MatchError::invalid_parameter(
                "outliers",
                format!("must lie in [0, 1), got {}", self.outliers),
            );
        }
        MatchError::check_range("em_points", self.em_points, 16..=crate::SAMPLE_POINTS)?;
        MatchError::check_range_of("refine_k", self.refine_k, self.k..=64, "k..=64")?;
        if self.refine_step == 0 {
            return MatchError::invalid_parameter("refine_step", "at least 1".into());
        }
        MatchError::check_range_of(
            "screening_k",
            self.screening_k,
            self.k..=self.refine_k,
            "k..=refine_k",
        )?;
        MatchError::check_range(
            "screening_points",
            self.screening_points,
            16..=crate::SAMPLE_POINTS,
        )?;
        if let Some(compare_k) = self.compare_k {
            MatchError::check_range_of(
                "compare_k",
                compare_k,
                self.k..=self.refine_k,
                "k..=refine_k",
            )?;
        }
        if let NearestSearch::Descent(breadth) = self.search {
            MatchError::check_range("search.descent", breadth, 1..=1024)?;
        }
        MatchError::check_range("refine_breadth", self.refine_breadth, 1..=1024)?;
        MatchError::check_range("candidates", self.candidates, 1..=256)?;
        MatchError::check_range_of(
            "finalists",
            self.finalists,
            1..=self.candidates,
            "1..=candidates",
        )?;
        MatchError::check_range_of(
            "prescreened",
            self.prescreened,
            self.finalists..=256,
            "finalists..=256",
        )?;
        MatchError::check_range(
            "prescreen_points",
            self.prescreen_points,
            16..=crate::SAMPLE_POINTS,
        )
    }
}
