//! Shortcuts: a change of topology read off the map, and cut away.
//!
//! A weld (the topology class) joins two parts of Y that lie close in
//! space but far apart along the surface by a tube of faces. The tube is
//! a handle, and Y's low eigenfunctions follow the shortcut it makes, so
//! the whole map can bend towards it. Under a map that is right away from
//! the welds, the tubes show themselves: their edges join vertices whose
//! images lie close in space on X but far apart along X's edges. Y
//! without the faces of those edges has small holes where it had handles,
//! which its basis hardly sees, and fm matches it again.

use mesh_core::geometry::{Vec3, dist};
use mesh_core::mesh::mean_edge_length;
use mesh_core::{Topology, TriMesh};
use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// The edges of Y (indices into `topo_y.edges`) that `map` (Y to X) sends
/// across a shortcut: their ends' images lie within `2 l` of each other in
/// space but farther than `ratio * l` apart along X's edges, where `l` is
/// the edge's length (Y scaled to X's area) or X's mean edge, whichever is
/// longer. Images farther apart in space are a tear of the map, not a
/// shortcut ([`crate::tears`]).
pub fn shortcut_edges(
    x: &TriMesh,
    topo_x: &Topology,
    y: &TriMesh,
    topo_y: &Topology,
    map: &[u32],
    ratio: f64,
) -> Vec<u32> {
    let scale = (x.area() / y.area().max(f64::MIN_POSITIVE)).sqrt();
    let (px, py) = (x.positions(), y.positions());
    let edge_x = mean_edge_length(px, &topo_x.edges);
    let graph = EdgeGraph::new(px, topo_x);
    topo_y
        .edges
        .par_iter()
        .enumerate()
        .map_init(HashMap::new, |scratch, (e, &[u, v])| {
            let (a, b) = (map[u as usize], map[v as usize]);
            if a == b {
                return None;
            }
            let l = (scale * dist(py[u as usize], py[v as usize])).max(edge_x);
            let apart_in_space = dist(px[a as usize], px[b as usize]);
            let across = apart_in_space <= 2.0 * l && !graph.within(a, b, ratio * l, scratch);
            across.then_some(e as u32)
        })
        .flatten()
        .collect()
}

/// Y without the faces of `edges`, if every vertex keeps a face and Y
/// keeps its number of pieces; `None` otherwise (the cut would leave
/// loose vertices or split Y, and the basis of such a shape is not Y's).
pub fn cut(y: &TriMesh, topo_y: &Topology, edges: &[u32]) -> Option<TriMesh> {
    let mut dropped = vec![false; y.faces().len()];
    for &e in edges {
        for &f in topo_y.edge_faces.row(e as usize) {
            dropped[f as usize] = true;
        }
    }
    let faces: Vec<[u32; 3]> = y
        .faces()
        .iter()
        .zip(&dropped)
        .filter(|(_, d)| !**d)
        .map(|(f, _)| *f)
        .collect();
    let mut used = vec![false; y.n_vertices()];
    for f in &faces {
        for &v in f {
            used[v as usize] = true;
        }
    }
    if used.contains(&false) {
        return None;
    }
    let mesh = TriMesh::new(y.positions().to_vec(), faces).ok()?;
    (mesh.topology().n_components() == topo_y.n_components()).then_some(mesh)
}

/// X's edge graph, for searches that stop at a radius.
struct EdgeGraph {
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
    lengths: Vec<f64>,
}

impl EdgeGraph {
    fn new(p: &[Vec3], topo: &Topology) -> Self {
        let nb = &topo.vertex_neighbors;
        let lengths = (0..nb.rows())
            .flat_map(|v| nb.row(v).iter().map(move |&w| dist(p[v], p[w as usize])))
            .collect();
        Self {
            offsets: nb.offsets().to_vec(),
            neighbors: nb.items().to_vec(),
            lengths,
        }
    }

    fn row(&self, v: u32) -> std::ops::Range<usize> {
        self.offsets[v as usize] as usize..self.offsets[v as usize + 1] as usize
    }

    /// Whether `b` is within `radius` of `a` along the edges (Dijkstra from
    /// `a`, stopped at the radius; `scratch` holds the distances met).
    fn within(&self, a: u32, b: u32, radius: f64, scratch: &mut HashMap<u32, f64>) -> bool {
        if self
            .row(a)
            .any(|i| self.neighbors[i] == b && self.lengths[i] <= radius)
        {
            return true;
        }
        scratch.clear();
        scratch.insert(a, 0.0);
        let mut heap = BinaryHeap::from([Front(0.0, a)]);
        while let Some(Front(d, v)) = heap.pop() {
            if v == b {
                return true;
            }
            if d > scratch[&v] {
                continue;
            }
            for i in self.row(v) {
                let (w, nd) = (self.neighbors[i], d + self.lengths[i]);
                if nd <= radius && scratch.get(&w).is_none_or(|&old| nd < old) {
                    scratch.insert(w, nd);
                    heap.push(Front(nd, w));
                }
            }
        }
        false
    }
}

/// A vertex on the search's front, least distance first.
struct Front(f64, u32);

impl PartialEq for Front {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Front {}

impl PartialOrd for Front {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Front {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;

    /// Two unit squares of a grid side by side in the plane z = 0, `gap`
    /// apart along x, and the same with a tube of two faces across the gap.
    fn two_sheets(gap: f64) -> (TriMesh, TriMesh) {
        let n = 8;
        let mut positions = Vec::new();
        let mut faces = Vec::new();
        for sheet in 0..2 {
            let base = positions.len() as u32;
            let x0 = sheet as f64 * (1.0 + gap);
            for j in 0..=n {
                for i in 0..=n {
                    positions.push([x0 + i as f64 / n as f64, j as f64 / n as f64, 0.0]);
                }
            }
            let at = |i: u32, j: u32| base + j * (n as u32 + 1) + i;
            for j in 0..n as u32 {
                for i in 0..n as u32 {
                    faces.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                    faces.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
                }
            }
        }
        let open = TriMesh::new(positions.clone(), faces.clone()).unwrap_or_else(|e| panic!("{e}"));
        // The right edge of the first sheet's middle row to the left edge of
        // the second's.
        let side = (n as u32 + 1) * (n as u32 + 1);
        let (p0, p1) = (4 * (n as u32 + 1) + n as u32, 5 * (n as u32 + 1) + n as u32);
        let (q0, q1) = (side + 4 * (n as u32 + 1), side + 5 * (n as u32 + 1));
        faces.push([p0, q0, q1]);
        faces.push([p0, q1, p1]);
        let welded = TriMesh::new(positions, faces).unwrap_or_else(|e| panic!("{e}"));
        (open, welded)
    }

    #[test]
    fn the_tube_across_a_gap_is_found_and_cut_and_nothing_else() {
        // X: the two sheets joined by a long band, so that the sheets'
        // facing edges are close in space but far apart along X.
        let (open, welded) = two_sheets(0.125);
        let mut positions = open.positions().to_vec();
        let mut faces = open.faces().to_vec();
        let n = 8u32;
        let side = (n + 1) * (n + 1);
        // A band from the first sheet's bottom edge down, across and up to
        // the second's, one row of quads 1.5 deep on each side.
        let bottom = |s: u32, i: u32| s * side + i;
        let first_new = positions.len() as u32;
        for s in 0..2u32 {
            for i in 0..=n {
                let p = open.positions()[bottom(s, i) as usize];
                positions.push([p[0], -1.5, 0.0]);
            }
        }
        let low = |s: u32, i: u32| first_new + s * (n + 1) + i;
        for s in 0..2u32 {
            for i in 0..n {
                faces.push([low(s, i), low(s, i + 1), bottom(s, i + 1)]);
                faces.push([low(s, i), bottom(s, i + 1), bottom(s, i)]);
            }
        }
        faces.push([low(0, n), low(1, 0), low(1, 1)]);
        faces.push([low(0, n), low(1, 1), low(0, n - 1)]);
        let x = TriMesh::new(positions.clone(), faces.clone()).unwrap_or_else(|e| panic!("{e}"));
        // Y: the same with the tube across the gap.
        faces.extend_from_slice(&welded.faces()[open.faces().len()..]);
        let y = TriMesh::new(positions, faces).unwrap_or_else(|e| panic!("{e}"));
        let (topo_x, topo_y) = (x.topology(), y.topology());
        let identity: Vec<u32> = (0..y.n_vertices() as u32).collect();
        let found = shortcut_edges(&x, &topo_x, &y, &topo_y, &identity, 4.0);
        // The tube's two faces have three edges across the gap.
        let across: Vec<[u32; 2]> = found.iter().map(|&e| topo_y.edges[e as usize]).collect();
        assert_eq!(across.len(), 3, "{across:?}");
        for [u, v] in across {
            assert!((u < side) != (v < side), "{u} {v}");
        }
        let cut_y = cut(&y, &topo_y, &found).unwrap_or_else(|| panic!("not cut"));
        assert_eq!(cut_y.faces(), x.faces());
        // X under the identity has no shortcut.
        assert!(shortcut_edges(&x, &topo_x, &x, &topo_x, &identity, 4.0).is_empty());
    }

    #[test]
    fn a_cut_that_would_loosen_a_vertex_or_split_the_shape_is_refused() {
        let mesh = shapes::icosphere(1, 1.0);
        let topo = mesh.topology();
        // Every edge of vertex 0: it would keep no face.
        let star: Vec<u32> = (0..topo.edges.len() as u32)
            .filter(|&e| topo.edges[e as usize].contains(&0))
            .collect();
        assert!(cut(&mesh, &topo, &star).is_none());
        // The two sheets without their tube are two pieces, the welded one.
        let (_, welded) = two_sheets(0.125);
        let topo_w = welded.topology();
        let tube: Vec<u32> = (0..topo_w.edges.len() as u32)
            .filter(|&e| {
                let [u, v] = topo_w.edges[e as usize];
                (u < 81) != (v < 81)
            })
            .collect();
        assert!(cut(&welded, &topo_w, &tube).is_none());
    }
}
