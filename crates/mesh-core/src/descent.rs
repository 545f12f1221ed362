//! Nearest vertices of an embedding of a mesh, found by descent over the
//! mesh's edges from a seed vertex instead of by a kd-tree.
//!
//! An embedding that varies smoothly over the surface (a spectral one) has,
//! around any query, distances that fall towards the nearest vertex along
//! the mesh: from a seed near the answer, moving to the nearest neighbour
//! while it is nearer reaches it in a few steps, at a cost that does not
//! grow with the dimension as a kd-tree's does (above a few dimensions a
//! tree visits most of its leaves). The answer is a local minimum: the
//! nearest vertex wherever the seed lies in its basin, which a seed from a
//! nearby query (the same point in the previous step of a refinement, a
//! neighbour on the other mesh) almost always does. How often it is not,
//! and what that costs, is measured in docs/performance.md.

use crate::knn::squared_distance;
use crate::topology::Csr;
use rayon::prelude::*;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A vertex and its squared distance, ordered by distance then index.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Candidate(f64, u32);

impl Eq for Candidate {}

impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

/// Which vertices a search has met, reset in O(1) between queries by a
/// generation count.
struct Visited {
    mark: Vec<u32>,
    generation: u32,
}

impl Visited {
    fn new(n: usize) -> Self {
        Self {
            mark: vec![0; n],
            generation: 0,
        }
    }

    fn next_query(&mut self) {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.mark.fill(0);
            self.generation = 1;
        }
    }

    /// Marks `v`; whether it was unmarked.
    fn first_visit(&mut self, v: u32) -> bool {
        let seen = self.mark[v as usize] == self.generation;
        self.mark[v as usize] = self.generation;
        !seen
    }
}

/// A search over a mesh's vertex adjacency for the vertex of an embedding
/// nearest to a query.
#[derive(Clone, Copy, Debug)]
pub struct Descent<'a> {
    points: &'a [f64],
    dim: usize,
    neighbors: &'a Csr,
    breadth: usize,
}

impl<'a> Descent<'a> {
    /// The search over `points` (row-major, `dim` columns, one row per row
    /// of `neighbors`), keeping the `breadth` nearest vertices met as the
    /// front it expands (1: steepest descent; more: past shallow local
    /// minima, at about `breadth` times the cost). `None` if the sizes
    /// disagree.
    pub fn new(points: &'a [f64], dim: usize, neighbors: &'a Csr, breadth: usize) -> Option<Self> {
        (dim > 0 && points.len() == dim * neighbors.rows()).then_some(Self {
            points,
            dim,
            neighbors,
            breadth: breadth.max(1),
        })
    }

    fn distance(&self, v: u32, query: &[f64]) -> f64 {
        let p = &self.points[v as usize * self.dim..(v as usize + 1) * self.dim];
        let d = squared_distance(p, query);
        // A point with a non-finite coordinate is never an answer.
        if d.is_nan() { f64::INFINITY } else { d }
    }

    /// The nearest vertex to `query` found from `seed`, and its squared
    /// distance: a best-first search that expands the nearest unexpanded
    /// vertex met, while it is nearer than the `breadth`-th nearest met
    /// (ties by the lower index). A non-finite query, or a seed out of
    /// range, has no answer: `(u32::MAX, inf)`, as
    /// [`crate::knn::NearestNeighbors::nearest_batch`] reports it.
    pub fn nearest(&self, query: &[f64], seed: u32) -> (u32, f64) {
        self.nearest_with(query, seed, &mut Visited::new(self.neighbors.rows()))
    }

    fn nearest_with(&self, query: &[f64], seed: u32, visited: &mut Visited) -> (u32, f64) {
        let none = (u32::MAX, f64::INFINITY);
        if seed as usize >= self.neighbors.rows() || !query.iter().all(|v| v.is_finite()) {
            return none;
        }
        visited.next_query();
        visited.first_visit(seed);
        let start = Candidate(self.distance(seed, query), seed);
        let mut front = BinaryHeap::from([Reverse(start)]);
        // The `breadth` nearest met, farthest on top.
        let mut kept = BinaryHeap::from([start]);
        while let Some(Reverse(c)) = front.pop() {
            if kept.len() >= self.breadth && kept.peek().is_some_and(|far| c > *far) {
                break;
            }
            for &w in self.neighbors.row(c.1 as usize) {
                if !visited.first_visit(w) {
                    continue;
                }
                let met = Candidate(self.distance(w, query), w);
                if kept.len() < self.breadth || kept.peek().is_some_and(|far| met < *far) {
                    front.push(Reverse(met));
                    kept.push(met);
                    if kept.len() > self.breadth {
                        kept.pop();
                    }
                }
            }
        }
        let best = kept.into_iter().min().unwrap_or(start);
        if best.0.is_finite() {
            (best.1, best.0)
        } else {
            none
        }
    }

    /// [`Descent::nearest`] for every row of `queries` (row-major) from its
    /// seed, in parallel.
    pub fn nearest_batch(&self, queries: &[f64], seeds: &[u32]) -> Vec<(u32, f64)> {
        queries
            .par_chunks_exact(self.dim)
            .zip(seeds.par_iter())
            .map_init(
                || Visited::new(self.neighbors.rows()),
                |visited, (q, &s)| self.nearest_with(q, s, visited),
            )
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::knn::NearestNeighbors;
    use crate::shapes::icosphere;

    /// An icosphere's vertices, embedded by their coordinates and their
    /// squares (a smooth 6-D embedding), with its adjacency.
    fn sphere() -> (Vec<f64>, Csr) {
        let mesh = icosphere(4, 1.0);
        let points = mesh
            .positions()
            .iter()
            .flat_map(|&[x, y, z]| [x, y, z, x * x, y * y, 0.5 * z * z])
            .collect();
        (points, mesh.topology().vertex_neighbors)
    }

    #[test]
    fn from_any_seed_the_search_finds_the_nearest_vertex_of_a_smooth_embedding() {
        let (points, adjacency) = sphere();
        let n = adjacency.rows();
        let tree = NearestNeighbors::new(&points, 6);
        // Queries near the embedded surface, each from a far seed.
        let queries: Vec<f64> = (0..n)
            .step_by(7)
            .flat_map(|v| {
                let shift = 0.003 * (v % 5) as f64;
                points[v * 6..v * 6 + 6].iter().map(move |x| x + shift)
            })
            .collect();
        let seeds: Vec<u32> = (0..queries.len() / 6)
            .map(|i| ((i * 131) % n) as u32)
            .collect();
        let exact = tree.nearest_batch(&queries);
        for breadth in [1, 4] {
            let search = Descent::new(&points, 6, &adjacency, breadth).unwrap();
            let found = search.nearest_batch(&queries, &seeds);
            let same = found.iter().zip(&exact).filter(|(a, b)| a.1 == b.1).count();
            assert_eq!(
                same,
                found.len(),
                "breadth {breadth}: {same} of {}",
                found.len()
            );
        }
    }

    #[test]
    fn a_broader_search_passes_a_local_minimum_that_steepest_descent_stops_at() {
        // A path whose values fall to a local minimum at 6, rise a little and
        // fall to the global one at 10.
        let values = [9.0, 8.0, 7.0, 6.0, 5.0, 4.0, 3.0, 4.0, 4.5, 1.0, 0.0];
        let n = values.len() as u32;
        let path = Csr::from_pairs(
            values.len(),
            (0..n - 1).flat_map(|i| [(i, i + 1), (i + 1, i)]),
        );
        let at = |breadth| {
            Descent::new(&values, 1, &path, breadth)
                .unwrap()
                .nearest(&[0.0], 0)
        };
        assert_eq!(at(1), (6, 9.0));
        assert_eq!(at(4), (10, 0.0));
    }

    #[test]
    fn a_search_stops_where_no_neighbour_is_nearer_and_rejects_bad_input() {
        let (points, adjacency) = sphere();
        let search = Descent::new(&points, 6, &adjacency, 1).unwrap();
        let q = &points[12 * 6..13 * 6];
        assert_eq!(search.nearest(q, 12), (12, 0.0));
        let mut bad = q.to_vec();
        bad[3] = f64::NAN;
        assert_eq!(search.nearest(&bad, 12).0, u32::MAX);
        assert_eq!(search.nearest(q, u32::MAX - 1).0, u32::MAX);
        assert!(Descent::new(&points[1..], 6, &adjacency, 1).is_none());
    }
}
