//! Shortest paths along the edges of the mesh (Dijkstra 1959).
//!
//! An upper bound on the geodesic distance (paths are restricted to edges), exact
//! for distances measured along the edge graph. Cost `O(E log V)` per source with
//! a binary heap; no setup beyond the edge lengths.

use crate::source::{Source, seeds};
use mesh_core::{MeshError, Result, Topology, TriMesh, geometry};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// A heap entry: tentative distance and vertex, smallest distance first.
#[derive(Clone, Copy, PartialEq)]
pub(crate) struct Entry(pub f64, pub u32);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

/// Check the output row, fill it with infinity, set the sources' initial values
/// and return the heap of the front that starts from them.
pub(crate) fn start_front(
    mesh: &TriMesh,
    sources: &[Source],
    out: &mut [f64],
) -> Result<BinaryHeap<Entry>> {
    check_output(out, mesh.n_vertices())?;
    out.fill(f64::INFINITY);
    seed_front(mesh, sources, out, |_| ())
}

/// An output row must have one entry per vertex.
pub(crate) fn check_output(out: &[f64], n: usize) -> Result<()> {
    if out.len() != n {
        return Err(MeshError::SizeMismatch {
            what: "output entries",
            found: out.len(),
            expected: n,
        });
    }
    Ok(())
}

/// Set the sources' initial values in `out` (infinite where not yet
/// reached) and return the heap of the front that starts from them;
/// `written(v)` is told each vertex whose value leaves infinity.
pub(crate) fn seed_front(
    mesh: &TriMesh,
    sources: &[Source],
    out: &mut [f64],
    mut written: impl FnMut(u32),
) -> Result<BinaryHeap<Entry>> {
    let mut heap = BinaryHeap::new();
    for (v, d) in seeds(mesh, sources)? {
        if d < out[v as usize] {
            if out[v as usize] == f64::INFINITY {
                written(v);
            }
            out[v as usize] = d;
            heap.push(Entry(d, v));
        }
    }
    Ok(heap)
}

/// Dijkstra distances on the edge graph of one mesh.
#[derive(Clone, Debug)]
pub struct Dijkstra {
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
    lengths: Vec<f64>,
    mesh: TriMesh,
}

impl Dijkstra {
    /// Prepare the edge graph of `mesh`.
    pub fn new(mesh: &TriMesh, topo: &Topology) -> Self {
        let p = mesh.positions();
        let nb = &topo.vertex_neighbors;
        let mut lengths = Vec::with_capacity(nb.len());
        for v in 0..nb.rows() {
            for &w in nb.row(v) {
                lengths.push(geometry::dist(p[v], p[w as usize]));
            }
        }
        Self {
            offsets: nb.offsets().to_vec(),
            neighbors: nb.items().to_vec(),
            lengths,
            mesh: mesh.clone(),
        }
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Whether vertex `b` lies within `radius` of vertex `a` along the
    /// edges: a search from `a` that never passes the radius, so its cost
    /// is that of the ball, not of the mesh (`scratch` holds the distances
    /// it meets, cleared first; reuse it across calls).
    pub fn within(&self, a: u32, b: u32, radius: f64, scratch: &mut HashMap<u32, f64>) -> bool {
        scratch.clear();
        scratch.insert(a, 0.0);
        let mut heap = BinaryHeap::from([Entry(0.0, a)]);
        while let Some(Entry(d, v)) = heap.pop() {
            if v == b {
                return true;
            }
            if d > scratch[&v] {
                continue;
            }
            let (s, e) = (
                self.offsets[v as usize] as usize,
                self.offsets[v as usize + 1] as usize,
            );
            for i in s..e {
                let (w, nd) = (self.neighbors[i], d + self.lengths[i]);
                if nd <= radius && scratch.get(&w).is_none_or(|&old| nd < old) {
                    scratch.insert(w, nd);
                    heap.push(Entry(nd, w));
                }
            }
        }
        false
    }

    /// Edge-path distances from the nearest of `sources`, infinite where
    /// unreachable, stopping once every vertex of `targets` (all vertices if
    /// empty) is settled; the vertices not settled by then are set to
    /// infinity, so every finite value is final.
    pub fn distances_until(
        &self,
        sources: &[Source],
        out: &mut [f64],
        targets: &[u32],
    ) -> Result<()> {
        let mut heap = start_front(&self.mesh, sources, out)?;
        let mut pending = crate::Pending::new(self.n_vertices(), targets)?;
        let mut settled = vec![false; if targets.is_empty() { 0 } else { out.len() }];
        while let Some(Entry(d, v)) = heap.pop() {
            if d > out[v as usize] {
                continue;
            }
            if let Some(s) = settled.get_mut(v as usize) {
                *s = true;
            }
            if pending.reached(v) {
                crate::Pending::forget_unsettled(out, &settled);
                return Ok(());
            }
            let (s, e) = (
                self.offsets[v as usize] as usize,
                self.offsets[v as usize + 1] as usize,
            );
            for i in s..e {
                let w = self.neighbors[i];
                let nd = d + self.lengths[i];
                if nd < out[w as usize] {
                    out[w as usize] = nd;
                    heap.push(Entry(nd, w));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;

    #[test]
    fn within_agrees_with_the_whole_search() {
        let mesh = shapes::icosphere(2, 1.0);
        let dijkstra = Dijkstra::new(&mesh, &mesh.topology());
        let mut all = vec![0.0; mesh.n_vertices()];
        dijkstra
            .distances_until(&[Source::Vertex(0)], &mut all, &[])
            .unwrap_or_else(|e| panic!("{e}"));
        let mut scratch = HashMap::new();
        for radius in [0.1, 0.5, 1.5] {
            for (b, &d) in all.iter().enumerate() {
                assert_eq!(
                    dijkstra.within(0, b as u32, radius, &mut scratch),
                    d <= radius,
                    "vertex {b} at {d}, radius {radius}"
                );
            }
        }
    }
}
