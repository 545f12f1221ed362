//! Nearest-neighbour search in low-dimensional spaces: kiddo's immutable
//! kd-tree for 3-D points and spectral embeddings of up to
//! [`KD_TREE_MAX_DIM`] dimensions. Above that, a tree over the first
//! [`KD_TREE_MAX_DIM`] coordinates bounds the search, since a distance in
//! the first coordinates is at most the whole distance: a few of the tree's
//! nearest give a radius, and every point within it in the first
//! coordinates is measured in full. That is exact, and fast where the last
//! coordinates carry little of the spread, as in a spectral embedding.
//!
//! Points are rows of a flat row-major array (`n * dim` values); the
//! dimension is chosen at run time and dispatched to a tree of that
//! compile-time dimension. Build is `O(n log n)`; a query visits `O(log n)`
//! leaves on well-spread data. Points with a non-finite coordinate are
//! never reported, and a non-finite query has no neighbour. Among points at
//! the same distance the tree reports whichever its traversal meets first;
//! above [`KD_TREE_MAX_DIM`] dimensions the lowest index, as brute force
//! would. kiddo against the kd-tree written here before is measured in
//! docs/performance.md ("Peers").

use kiddo::SquaredEuclidean;
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use rayon::prelude::*;
use std::cmp::Ordering;
use std::fmt;
use std::num::NonZero;
use std::sync::Arc;

/// Above this many dimensions [`NearestNeighbors`] bounds its search by a
/// tree over the first this many coordinates.
pub const KD_TREE_MAX_DIM: usize = 16;

/// Points per kiddo leaf (kiddo's default).
const BUCKET: usize = 32;

/// A kd-tree over the finite points in one compile-time dimension; items
/// are positions in that finite subset.
trait Tree: Send + Sync {
    /// The nearest item and its squared distance.
    fn nearest(&self, q: &[f64]) -> (u32, f64);
    /// The `n` nearest items, nearest first.
    fn nearest_n(&self, q: &[f64], n: NonZero<usize>) -> Vec<(u32, f64)>;
    /// Every item within squared distance `r2` (inclusive), in no order.
    fn within(&self, q: &[f64], r2: f64) -> Vec<u32>;
}

struct Fixed<const K: usize>(ImmutableKdTree<f64, u32, K, BUCKET>);

impl<const K: usize> Fixed<K> {
    fn build(points: &[f64]) -> Self {
        let rows: Vec<[f64; K]> = points
            .chunks_exact(K)
            .map(|row| std::array::from_fn(|d| row[d]))
            .collect();
        Self(ImmutableKdTree::new_from_slice(&rows))
    }

    fn point(q: &[f64]) -> [f64; K] {
        std::array::from_fn(|d| q[d])
    }
}

impl<const K: usize> Tree for Fixed<K> {
    fn nearest(&self, q: &[f64]) -> (u32, f64) {
        let found = self.0.nearest_one::<SquaredEuclidean>(&Self::point(q));
        (found.item, found.distance)
    }

    fn nearest_n(&self, q: &[f64], n: NonZero<usize>) -> Vec<(u32, f64)> {
        self.0
            .nearest_n::<SquaredEuclidean>(&Self::point(q), n)
            .into_iter()
            .map(|found| (found.item, found.distance))
            .collect()
    }

    fn within(&self, q: &[f64], r2: f64) -> Vec<u32> {
        self.0
            .within_unsorted::<SquaredEuclidean>(&Self::point(q), r2)
            .into_iter()
            .map(|found| found.item)
            .collect()
    }
}

/// Nearest items of a [`Search::Prefix`] tree that set its search radius.
const PREFIX_SEEDS: usize = 4;

/// Relative margin on a [`Search::Prefix`] radius: the tree sums the first
/// coordinates' terms in its own order, so its partial distance may exceed
/// the same terms summed here in the last bits.
const PREFIX_MARGIN: f64 = 1e-9;

/// The tree for `dim`-dimensional rows, `1 <= dim <= KD_TREE_MAX_DIM`.
fn tree_for(points: &[f64], dim: usize) -> Arc<dyn Tree> {
    macro_rules! dispatch {
        ($($k:literal)*) => {
            match dim {
                $($k => Arc::new(Fixed::<$k>::build(points)) as Arc<dyn Tree>,)*
                _ => Arc::new(Fixed::<KD_TREE_MAX_DIM>::build(points)),
            }
        };
    }
    dispatch!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15)
}

/// How the points are searched.
#[derive(Clone)]
enum Search {
    /// A kd-tree over the finite points, with each one's original index.
    Tree { tree: Arc<dyn Tree>, ids: Vec<u32> },
    /// A kd-tree over the first [`KD_TREE_MAX_DIM`] coordinates of the
    /// finite points, with each one's original index, and every point whole.
    Prefix {
        tree: Arc<dyn Tree>,
        ids: Vec<u32>,
        points: Vec<f64>,
    },
}

/// Nearest-neighbour index over a fixed point set.
#[derive(Clone)]
pub struct NearestNeighbors {
    dim: usize,
    len: usize,
    search: Search,
}

impl fmt::Debug for NearestNeighbors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let search = match self.search {
            Search::Tree { .. } => "kd-tree",
            Search::Prefix { .. } => "kd-tree over the first coordinates",
        };
        f.debug_struct("NearestNeighbors")
            .field("dim", &self.dim)
            .field("len", &self.len)
            .field("search", &search)
            .finish()
    }
}

/// The squared distance between two rows, its terms summed in order.
pub(crate) fn squared_distance(p: &[f64], q: &[f64]) -> f64 {
    p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum()
}

/// Orders `(index, squared distance)` by distance, then index.
fn by_distance(a: &(u32, f64), b: &(u32, f64)) -> Ordering {
    a.1.total_cmp(&b.1).then(a.0.cmp(&b.0))
}

impl NearestNeighbors {
    /// Index `points` (row-major, `dim` values per point). `dim` must be positive
    /// and divide `points.len()`; non-finite coordinates are allowed but never
    /// reported as nearest.
    pub fn new(points: &[f64], dim: usize) -> Self {
        assert!(
            dim > 0 && points.len().is_multiple_of(dim),
            "points must hold whole rows"
        );
        let len = points.len() / dim;
        let finite_rows = || {
            points
                .chunks_exact(dim)
                .enumerate()
                .filter(|(_, row)| row.iter().all(|c| c.is_finite()))
        };
        let ids: Vec<u32> = finite_rows().map(|(i, _)| i as u32).collect();
        let tree_dim = dim.min(KD_TREE_MAX_DIM);
        let tree = if ids.len() == len && tree_dim == dim {
            tree_for(points, dim)
        } else {
            let indexed: Vec<f64> = finite_rows()
                .flat_map(|(_, row)| &row[..tree_dim])
                .copied()
                .collect();
            tree_for(&indexed, tree_dim)
        };
        let search = if tree_dim < dim {
            Search::Prefix {
                tree,
                ids,
                points: points.to_vec(),
            }
        } else {
            Search::Tree { tree, ids }
        };
        Self { dim, len, search }
    }

    /// Index 3-D points.
    pub fn from_points3(points: &[[f64; 3]]) -> Self {
        let flat: Vec<f64> = points.iter().flatten().copied().collect();
        Self::new(&flat, 3)
    }

    /// Dimension of the points.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the index holds no points.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The nearest point to `q`: `(index, squared distance)`, or `None` if no
    /// point is at a finite distance.
    pub fn nearest(&self, q: &[f64]) -> Option<(u32, f64)> {
        assert_eq!(q.len(), self.dim, "query dimension");
        match &self.search {
            Search::Tree { tree, ids } => {
                if ids.is_empty() || !q.iter().all(|c| c.is_finite()) {
                    return None;
                }
                let (item, d) = tree.nearest(q);
                d.is_finite().then(|| (ids[item as usize], d))
            }
            Search::Prefix { tree, ids, points } => self
                .prefix_knn((tree.as_ref(), ids, points), q, 1)
                .into_iter()
                .next(),
        }
    }

    /// The `k` nearest points to `q`, nearest first (then by index), as
    /// `(index, squared distance)`.
    pub fn knn(&self, q: &[f64], k: usize) -> Vec<(u32, f64)> {
        assert_eq!(q.len(), self.dim, "query dimension");
        let Some(k) = NonZero::new(k) else {
            return Vec::new();
        };
        let mut found: Vec<(u32, f64)> = match &self.search {
            Search::Tree { tree, ids } => {
                if ids.is_empty() || !q.iter().all(|c| c.is_finite()) {
                    return Vec::new();
                }
                tree.nearest_n(q, k)
                    .into_iter()
                    .filter(|(_, d)| d.is_finite())
                    .map(|(item, d)| (ids[item as usize], d))
                    .collect()
            }
            Search::Prefix { tree, ids, points } => {
                self.prefix_knn((tree.as_ref(), ids, points), q, k.get())
            }
        };
        found.sort_by(by_distance);
        found
    }

    /// [`NearestNeighbors::knn`] for many queries (row-major), in parallel.
    pub fn knn_batch(&self, queries: &[f64], k: usize) -> Vec<Vec<(u32, f64)>> {
        queries
            .par_chunks(self.dim)
            .map(|q| self.knn(q, k))
            .collect()
    }

    /// Nearest point of every query (row-major), in parallel; `(u32::MAX,
    /// inf)` for a query with none.
    pub fn nearest_batch(&self, queries: &[f64]) -> Vec<(u32, f64)> {
        queries
            .par_chunks(self.dim)
            .map(|q| self.nearest(q).unwrap_or((u32::MAX, f64::INFINITY)))
            .collect()
    }

    /// The `k` nearest points of a [`Search::Prefix`] index, in no order: the
    /// `k`-th least whole distance among the tree's nearest in the first
    /// coordinates is the radius within which every point is measured.
    fn prefix_knn(
        &self,
        (tree, ids, points): (&dyn Tree, &[u32], &[f64]),
        q: &[f64],
        k: usize,
    ) -> Vec<(u32, f64)> {
        if ids.is_empty() || !q.iter().all(|c| c.is_finite()) {
            return Vec::new();
        }
        let whole = |item: u32| {
            let i = ids[item as usize];
            let p = &points[i as usize * self.dim..(i as usize + 1) * self.dim];
            (i, squared_distance(p, q))
        };
        let head = &q[..KD_TREE_MAX_DIM];
        let seeds = NonZero::new(k.max(PREFIX_SEEDS)).unwrap_or(NonZero::<usize>::MIN);
        let mut near: Vec<(u32, f64)> = tree
            .nearest_n(head, seeds)
            .into_iter()
            .map(|(item, _)| whole(item))
            .collect();
        near.sort_by(by_distance);
        let radius = near.get(k - 1).map_or(f64::INFINITY, |&(_, d)| d);
        let mut found: Vec<(u32, f64)> = if radius.is_finite() {
            let r2 = radius * (1.0 + PREFIX_MARGIN) + f64::MIN_POSITIVE;
            tree.within(head, r2).into_iter().map(whole).collect()
        } else {
            // Fewer finite points than `k`, or a distance past f64's range.
            self.distances(points, q).collect()
        };
        found.retain(|(_, d)| d.is_finite());
        if found.len() > k {
            found.select_nth_unstable_by(k - 1, by_distance);
            found.truncate(k);
        }
        found
    }

    /// Every point's index and squared distance to `q`, the finite ones only.
    fn distances<'a>(
        &self,
        points: &'a [f64],
        q: &'a [f64],
    ) -> impl Iterator<Item = (u32, f64)> + 'a {
        points
            .chunks_exact(self.dim)
            .enumerate()
            .map(move |(i, p)| (i as u32, squared_distance(p, q)))
            .filter(|(_, d)| d.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pseudo_random(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect()
    }

    #[test]
    fn kd_tree_agrees_with_brute_force() {
        for dim in [1, 3, 6, 20] {
            let pts = pseudo_random(700 * dim, 7 + dim as u64);
            let tree = NearestNeighbors::new(&pts, dim);
            let qs = pseudo_random(40 * dim, 99);
            for q in qs.chunks(dim) {
                let got = tree.knn(q, 5);
                assert_eq!(got, brute_knn(&pts, dim, q, 5), "dim {dim}");
                assert_eq!(tree.nearest(q), Some(got[0]), "dim {dim}");
            }
        }
    }

    /// Brute force's `k` nearest: by distance, then index.
    fn brute_knn(pts: &[f64], dim: usize, q: &[f64], k: usize) -> Vec<(u32, f64)> {
        let mut all: Vec<(u32, f64)> = pts
            .chunks(dim)
            .enumerate()
            .map(|(i, p)| {
                (
                    i as u32,
                    p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum(),
                )
            })
            .filter(|(_, d): &(u32, f64)| d.is_finite())
            .collect();
        all.sort_by(by_distance);
        all.truncate(k);
        all
    }

    #[test]
    fn above_the_tree_dimension_the_answers_are_brute_forces() {
        // 48 coordinates of a curve, the later ones small (as in a spectral
        // embedding), with repeated points (ties) and a point whose last
        // coordinate is not finite.
        let dim = 48;
        let mut pts: Vec<f64> = (0..900)
            .flat_map(|i| {
                let t = (i % 300) as f64 * 0.021;
                (0..dim).map(move |c| (t * (c + 1) as f64).sin() / (c + 1) as f64)
            })
            .collect();
        pts[5 * dim + dim - 1] = f64::NAN;
        let index = NearestNeighbors::new(&pts, dim);
        let queries = pseudo_random(60 * dim, 11);
        let on_curve = pts[7 * dim..8 * dim].to_vec();
        for q in queries
            .chunks(dim)
            .chain([&on_curve[..], &pts[5 * dim..6 * dim]])
        {
            if !q.iter().all(|c| c.is_finite()) {
                assert!(index.nearest(q).is_none());
                continue;
            }
            let brute = brute_knn(&pts, dim, q, 7);
            assert_eq!(index.knn(q, 7), brute);
            assert_eq!(index.nearest(q), Some(brute[0]));
        }
        // Points 7, 307 and 607 are the same: the lowest index is nearest.
        assert_eq!(index.nearest(&on_curve), Some((7, 0.0)));
        assert!(index.knn(&on_curve, 900).iter().all(|&(i, _)| i != 5));
    }

    #[test]
    fn ties_on_a_grid_give_a_nearest_point() {
        // A grid has many equidistant points: `nearest` reports one at the
        // least distance, `knn` the tied ones in index order.
        let pts: Vec<f64> = (0..400)
            .flat_map(|i| [(i % 20) as f64, (i / 20) as f64])
            .collect();
        let tree = NearestNeighbors::new(&pts, 2);
        for q in pseudo_random(2 * 300, 5).chunks(2) {
            let q = [(q[0] * 40.0).round() / 2.0, (q[1] * 40.0).round() / 2.0];
            let d2 = |i: u32| {
                let p = &pts[2 * i as usize..2 * i as usize + 2];
                (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)
            };
            let least = (0..400).map(d2).fold(f64::INFINITY, f64::min);
            let (i, d) = tree.nearest(&q).unwrap();
            assert_eq!((d, d2(i)), (least, least), "{q:?}");
            let four = tree.knn(&q, 4);
            assert!(
                four.windows(2).all(|w| by_distance(&w[0], &w[1]).is_lt()),
                "{four:?}"
            );
            assert_eq!(four[0].1, least, "{q:?}");
        }
    }

    #[test]
    fn non_finite_points_and_queries_are_never_nearest() {
        for dim in [3, 20] {
            let mut pts = pseudo_random(50 * dim, 3);
            pts[0] = f64::NAN;
            pts[dim] = f64::INFINITY;
            let tree = NearestNeighbors::new(&pts, dim);
            assert_eq!(tree.len(), 50);
            // Queries at points 0 and 1 find neither.
            let at = |i: usize| pts[i * dim..(i + 1) * dim].to_vec();
            let mut q0 = at(0);
            q0[0] = 0.5;
            assert!(tree.nearest(&q0).unwrap().0 > 1, "dim {dim}");
            assert!(
                tree.knn(&at(2), 50).iter().all(|&(i, _)| i > 1),
                "dim {dim}"
            );
            assert_eq!(tree.knn(&at(2), 50).len(), 48, "dim {dim}");
            let mut bad = at(2);
            bad[1] = f64::NAN;
            assert!(tree.nearest(&bad).is_none(), "dim {dim}");
            assert!(tree.knn(&bad, 3).is_empty(), "dim {dim}");
        }
        let all_bad = NearestNeighbors::new(&[f64::NAN; 9], 3);
        assert!(all_bad.nearest(&[0.0; 3]).is_none());
    }

    #[test]
    fn repeated_points_are_found() {
        // 500 copies of two points: every query finds one at distance 0.
        let pts: Vec<f64> = (0..1000)
            .flat_map(|i| {
                if i % 2 == 0 {
                    [1.0, 2.0, 3.0]
                } else {
                    [1.0, 2.0, 4.0]
                }
            })
            .collect();
        let tree = NearestNeighbors::new(&pts, 3);
        let (i, d) = tree.nearest(&[1.0, 2.0, 4.0]).unwrap();
        assert_eq!((i % 2, d), (1, 0.0));
        let near = tree.knn(&[1.0, 2.0, 3.0], 10);
        assert!(
            near.iter().all(|&(i, d)| i % 2 == 0 && d == 0.0),
            "{near:?}"
        );
    }

    #[test]
    fn exact_hits_and_small_sets() {
        let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
        let t = NearestNeighbors::from_points3(&pts);
        assert_eq!(t.nearest(&[0.9, 0.1, 0.0]).unwrap().0, 1);
        assert_eq!(t.knn(&[0.0, 0.0, 0.0], 10).len(), 3);
        let e = NearestNeighbors::new(&[], 3);
        assert!(e.nearest(&[0.0, 0.0, 0.0]).is_none());
    }
}
