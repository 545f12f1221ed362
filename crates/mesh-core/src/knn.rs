//! Nearest-neighbour search in low-dimensional spaces: kiddo's immutable
//! kd-tree for 3-D points and spectral embeddings of up to
//! [`KD_TREE_MAX_DIM`] dimensions, brute force above, where a kd-tree no
//! longer prunes.
//!
//! Points are rows of a flat row-major array (`n * dim` values); the
//! dimension is chosen at run time and dispatched to a tree of that
//! compile-time dimension. Build is `O(n log n)`; a query visits `O(log n)`
//! leaves on well-spread data. Points with a non-finite coordinate are
//! never reported, and a non-finite query has no neighbour. Among points at
//! the same distance the tree reports whichever its traversal meets first;
//! brute force, the lowest index. kiddo against the kd-tree written here
//! before is measured in docs/performance.md ("Peers").

use kiddo::SquaredEuclidean;
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use rayon::prelude::*;
use std::cmp::Ordering;
use std::fmt;
use std::num::NonZero;
use std::sync::Arc;

/// Above this many dimensions [`NearestNeighbors`] searches by brute force.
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
}

/// The tree for `dim`-dimensional rows, or `None` above
/// [`KD_TREE_MAX_DIM`].
fn tree_for(points: &[f64], dim: usize) -> Option<Arc<dyn Tree>> {
    macro_rules! dispatch {
        ($($k:literal)*) => {
            match dim {
                $($k => Some(Arc::new(Fixed::<$k>::build(points)) as Arc<dyn Tree>),)*
                _ => None,
            }
        };
    }
    dispatch!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
}

/// How the points are searched.
#[derive(Clone)]
enum Search {
    /// Every point (all of them, non-finite ones included) in turn.
    Brute(Vec<f64>),
    /// A kd-tree over the finite points, with each one's original index.
    Tree { tree: Arc<dyn Tree>, ids: Vec<u32> },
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
            Search::Brute(_) => "brute force",
            Search::Tree { .. } => "kd-tree",
        };
        f.debug_struct("NearestNeighbors")
            .field("dim", &self.dim)
            .field("len", &self.len)
            .field("search", &search)
            .finish()
    }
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
        let brute = || Self {
            dim,
            len,
            search: Search::Brute(points.to_vec()),
        };
        if dim > KD_TREE_MAX_DIM {
            return brute();
        }
        let finite_rows = || {
            points
                .chunks_exact(dim)
                .enumerate()
                .filter(|(_, row)| row.iter().all(|c| c.is_finite()))
        };
        let ids: Vec<u32> = finite_rows().map(|(i, _)| i as u32).collect();
        let tree = if ids.len() == len {
            tree_for(points, dim)
        } else {
            let finite: Vec<f64> = finite_rows().flat_map(|(_, row)| row).copied().collect();
            tree_for(&finite, dim)
        };
        match tree {
            Some(tree) => Self {
                dim,
                len,
                search: Search::Tree { tree, ids },
            },
            None => brute(),
        }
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
            Search::Brute(points) => {
                let mut best: Option<(u32, f64)> = None;
                for (i, d) in self.distances(points, q) {
                    if best.is_none_or(|(_, b)| d < b) {
                        best = Some((i, d));
                    }
                }
                best
            }
            Search::Tree { tree, ids } => {
                if ids.is_empty() || !q.iter().all(|c| c.is_finite()) {
                    return None;
                }
                let (item, d) = tree.nearest(q);
                d.is_finite().then(|| (ids[item as usize], d))
            }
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
            Search::Brute(points) => {
                let mut all: Vec<(u32, f64)> = self.distances(points, q).collect();
                if all.len() > k.get() {
                    all.select_nth_unstable_by(k.get() - 1, by_distance);
                    all.truncate(k.get());
                }
                all
            }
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

    /// Every point's index and squared distance to `q`, the finite ones only.
    fn distances<'a>(
        &self,
        points: &'a [f64],
        q: &'a [f64],
    ) -> impl Iterator<Item = (u32, f64)> + 'a {
        points
            .chunks_exact(self.dim)
            .enumerate()
            .map(move |(i, p)| {
                let d: f64 = p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum();
                (i as u32, d)
            })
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
                let mut brute: Vec<(u32, f64)> = pts
                    .chunks(dim)
                    .enumerate()
                    .map(|(i, p)| {
                        (
                            i as u32,
                            p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum(),
                        )
                    })
                    .collect();
                brute.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
                assert_eq!(got, brute[..5].to_vec(), "dim {dim}");
                assert_eq!(tree.nearest(q), Some(got[0]), "dim {dim}");
            }
        }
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
