//! Nearest-neighbour search in low-dimensional spaces: a kd-tree for 3-D points
//! and spectral embeddings of a few dimensions, and brute force above
//! [`KD_TREE_MAX_DIM`] dimensions where a kd-tree no longer prunes.
//!
//! Points are rows of a flat row-major array (`n * dim` values). Build is
//! `O(n log n)`; a query visits `O(log n)` leaves on well-spread data.

use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Above this many dimensions [`NearestNeighbors`] searches by brute force.
pub const KD_TREE_MAX_DIM: usize = 16;

const LEAF: usize = 12;

#[derive(Clone, Debug)]
enum Node {
    Leaf {
        start: u32,
        end: u32,
    },
    Split {
        dim: u16,
        value: f64,
        left: u32,
        right: u32,
    },
}

/// A max-heap entry ordered by squared distance.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Cand(f64, u32);
impl Eq for Cand {}
impl PartialOrd for Cand {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cand {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0).then(self.1.cmp(&o.1))
    }
}

/// Nearest-neighbour index over a fixed point set.
#[derive(Clone, Debug)]
pub struct NearestNeighbors {
    dim: usize,
    /// Points reordered so that every leaf is contiguous.
    points: Vec<f64>,
    /// Original index of every reordered point.
    ids: Vec<u32>,
    /// Empty for brute force.
    nodes: Vec<Node>,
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
        let n = points.len() / dim;
        let mut ids: Vec<u32> = (0..n as u32).collect();
        let mut nodes = Vec::new();
        if dim <= KD_TREE_MAX_DIM && n > LEAF {
            build(points, dim, &mut ids, 0, &mut nodes);
        }
        let mut reordered = Vec::with_capacity(points.len());
        for &i in &ids {
            reordered.extend_from_slice(&points[i as usize * dim..(i as usize + 1) * dim]);
        }
        Self {
            dim,
            points: reordered,
            ids,
            nodes,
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
        self.ids.len()
    }

    /// Whether the index holds no points.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The nearest point to `q`: `(index, squared distance)`, or `None` if empty.
    pub fn nearest(&self, q: &[f64]) -> Option<(u32, f64)> {
        assert_eq!(q.len(), self.dim, "query dimension");
        // The same visit as `knn(q, 1)` (so the same answer, ties included),
        // without its heap.
        let mut best = Best(f64::INFINITY, u32::MAX);
        self.visit(q, &mut best);
        (best.1 != u32::MAX).then(|| (self.ids[best.1 as usize], best.0))
    }

    /// The `k` nearest points to `q`, nearest first, as `(index, squared distance)`.
    pub fn knn(&self, q: &[f64], k: usize) -> Vec<(u32, f64)> {
        assert_eq!(q.len(), self.dim, "query dimension");
        let heap: BinaryHeap<Cand> = BinaryHeap::with_capacity(k + 1);
        if k == 0 || self.ids.is_empty() {
            return Vec::new();
        }
        let mut found = KBest { k, heap };
        self.visit(q, &mut found);
        let mut out: Vec<(u32, f64)> = found
            .heap
            .into_iter()
            .map(|c| (self.ids[c.1 as usize], c.0))
            .collect();
        out.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        out
    }

    /// [`NearestNeighbors::knn`] for many queries (row-major), in parallel.
    pub fn knn_batch(&self, queries: &[f64], k: usize) -> Vec<Vec<(u32, f64)>> {
        queries
            .par_chunks(self.dim)
            .map(|q| self.knn(q, k))
            .collect()
    }

    /// Nearest point of every query (row-major), in parallel.
    pub fn nearest_batch(&self, queries: &[f64]) -> Vec<(u32, f64)> {
        queries
            .par_chunks(self.dim)
            .map(|q| self.nearest(q).unwrap_or((u32::MAX, f64::INFINITY)))
            .collect()
    }

    /// Offer every point near `q` to `found`: the whole set by brute force,
    /// or the kd-tree's leaves, a far side only while it may hold a point
    /// nearer than `found`'s bound.
    fn visit(&self, q: &[f64], found: &mut impl Found) {
        if self.nodes.is_empty() {
            self.scan(q, 0, self.ids.len(), found);
        } else if !self.ids.is_empty() {
            self.search(0, q, found);
        }
    }

    fn scan(&self, q: &[f64], start: usize, end: usize, found: &mut impl Found) {
        for i in start..end {
            let p = &self.points[i * self.dim..(i + 1) * self.dim];
            let d: f64 = p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum();
            if d.is_finite() {
                found.offer(d, i as u32);
            }
        }
    }

    fn search(&self, node: usize, q: &[f64], found: &mut impl Found) {
        match self.nodes[node] {
            Node::Leaf { start, end } => self.scan(q, start as usize, end as usize, found),
            Node::Split {
                dim,
                value,
                left,
                right,
            } => {
                let diff = q[dim as usize] - value;
                let (near, far) = if diff < 0.0 {
                    (left, right)
                } else {
                    (right, left)
                };
                self.search(near as usize, q, found);
                if diff * diff < found.bound() {
                    self.search(far as usize, q, found);
                }
            }
        }
    }
}

/// What a search collects: it is offered points (squared distance, position
/// in the reordered set) and bounds the distance still worth visiting.
trait Found {
    fn offer(&mut self, d: f64, i: u32);
    fn bound(&self) -> f64;
}

/// The `k` nearest so far, in a max-heap.
struct KBest {
    k: usize,
    heap: BinaryHeap<Cand>,
}

impl Found for KBest {
    fn offer(&mut self, d: f64, i: u32) {
        if self.heap.len() < self.k {
            self.heap.push(Cand(d, i));
        } else if let Some(top) = self.heap.peek()
            && d < top.0
        {
            self.heap.pop();
            self.heap.push(Cand(d, i));
        }
    }

    fn bound(&self) -> f64 {
        if self.heap.len() < self.k {
            f64::INFINITY
        } else {
            self.heap.peek().map_or(f64::INFINITY, |c| c.0)
        }
    }
}

/// The nearest so far (`u32::MAX` for none yet).
struct Best(f64, u32);

impl Found for Best {
    fn offer(&mut self, d: f64, i: u32) {
        if self.1 == u32::MAX || d < self.0 {
            *self = Best(d, i);
        }
    }

    fn bound(&self) -> f64 {
        self.0
    }
}

/// Build the subtree over `ids[..]` whose first element sits at `offset` in the
/// final order; returns its node index.
fn build(points: &[f64], dim: usize, ids: &mut [u32], offset: usize, nodes: &mut Vec<Node>) -> u32 {
    let me = nodes.len() as u32;
    if ids.len() <= LEAF {
        nodes.push(Node::Leaf {
            start: offset as u32,
            end: (offset + ids.len()) as u32,
        });
        return me;
    }
    // Split the dimension of largest spread at the median.
    let coord = |i: u32, d: usize| points[i as usize * dim + d];
    let mut best = (0usize, -1.0f64);
    for d in 0..dim {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &i in ids.iter() {
            let c = coord(i, d);
            if c.is_finite() {
                lo = lo.min(c);
                hi = hi.max(c);
            }
        }
        if hi - lo > best.1 {
            best = (d, hi - lo);
        }
    }
    let d = best.0;
    let mid = ids.len() / 2;
    ids.select_nth_unstable_by(mid, |&a, &b| coord(a, d).total_cmp(&coord(b, d)));
    let value = coord(ids[mid], d);
    nodes.push(Node::Leaf { start: 0, end: 0 });
    let (l, r) = ids.split_at_mut(mid);
    let left = build(points, dim, l, offset, nodes);
    let right = build(points, dim, r, offset + mid, nodes);
    nodes[me as usize] = Node::Split {
        dim: d as u16,
        value,
        left,
        right,
    };
    me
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
    fn nearest_breaks_ties_as_knn_does() {
        // A grid has many equidistant points; both searches pick the same.
        let pts: Vec<f64> = (0..400)
            .flat_map(|i| [(i % 20) as f64, (i / 20) as f64])
            .collect();
        let tree = NearestNeighbors::new(&pts, 2);
        for q in pseudo_random(2 * 300, 5).chunks(2) {
            let q = [(q[0] * 40.0).round() / 2.0, (q[1] * 40.0).round() / 2.0];
            assert_eq!(tree.nearest(&q), tree.knn(&q, 1).first().copied(), "{q:?}");
        }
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
