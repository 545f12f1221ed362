//! Mesh connectivity in compressed (CSR) form: edges, adjacency, boundary loops,
//! connected components and manifoldness.

use crate::ids::FaceId;
use crate::mesh::{TriMesh, mean_edge_length};

/// Marker for "no face" in [`Topology::face_neighbor`] tables.
const NONE: u32 = u32::MAX;

/// A compressed sparse row table: row `i` is `items[offsets[i]..offsets[i + 1]]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Csr {
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl Csr {
    /// Build from `(row, item)` pairs; rows keep the order in which items arrive
    /// (a counting sort, linear time).
    pub fn from_pairs(rows: usize, pairs: impl Iterator<Item = (u32, u32)> + Clone) -> Self {
        let mut offsets = vec![0u32; rows + 1];
        for (r, _) in pairs.clone() {
            offsets[r as usize + 1] += 1;
        }
        for i in 0..rows {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut items = vec![0u32; offsets[rows] as usize];
        for (r, it) in pairs {
            let slot = &mut fill[r as usize];
            items[*slot as usize] = it;
            *slot += 1;
        }
        Self { offsets, items }
    }

    /// Number of rows.
    #[inline]
    pub fn rows(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The items of row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[u32] {
        &self.items[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Total number of items.
    #[inline]
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether the table holds no items.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The row offsets (length `rows + 1`).
    #[inline]
    pub fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// All items, row after row.
    #[inline]
    pub fn items(&self) -> &[u32] {
        &self.items
    }
}

/// Where a mesh fails to be a 2-manifold.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ManifoldReport {
    /// Edges shared by more than two faces.
    pub non_manifold_edges: Vec<u32>,
    /// Vertices whose faces form more than one fan (a pinch point).
    pub non_manifold_vertices: Vec<u32>,
    /// Interior edges traversed in the same direction by both faces.
    pub inconsistent_edges: Vec<u32>,
}

impl ManifoldReport {
    /// Edge- and vertex-manifold.
    pub fn is_manifold(&self) -> bool {
        self.non_manifold_edges.is_empty() && self.non_manifold_vertices.is_empty()
    }

    /// Manifold and consistently oriented.
    pub fn is_oriented_manifold(&self) -> bool {
        self.is_manifold() && self.inconsistent_edges.is_empty()
    }

    /// A one-line description of the first problems, for error messages.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(e) = self.non_manifold_edges.first() {
            parts.push(format!(
                "{} edges with more than two faces (first: edge {e})",
                self.non_manifold_edges.len()
            ));
        }
        if let Some(v) = self.non_manifold_vertices.first() {
            parts.push(format!(
                "{} pinched vertices (first: vertex {v})",
                self.non_manifold_vertices.len()
            ));
        }
        if let Some(e) = self.inconsistent_edges.first() {
            parts.push(format!(
                "{} inconsistently oriented edges (first: edge {e})",
                self.inconsistent_edges.len()
            ));
        }
        if parts.is_empty() {
            "manifold and consistently oriented".into()
        } else {
            parts.join(", ")
        }
    }
}

/// Connectivity of a [`TriMesh`], computed once in linear time (plus a sort of the
/// edges).
#[derive(Clone, Debug)]
pub struct Topology {
    /// Unique edges `[a, b]` with `a < b`, sorted.
    pub edges: Vec<[u32; 2]>,
    /// For face `f`, `face_edges[f][k]` is the edge joining corners `k` and `k + 1`.
    pub face_edges: Vec<[u32; 3]>,
    /// Faces of each edge (one on the boundary, two inside, more if non-manifold).
    pub edge_faces: Csr,
    /// Neighbouring vertices of each vertex, sorted.
    pub vertex_neighbors: Csr,
    /// Parallel to `vertex_neighbors`: the edge joining the vertex to that neighbour.
    pub vertex_edges: Csr,
    /// Faces incident to each vertex.
    pub vertex_faces: Csr,
    face_neighbors: Vec<[u32; 3]>,
    component_of: Vec<u32>,
    n_components: usize,
    boundary_loops: Vec<Vec<u32>>,
    manifold: ManifoldReport,
    n_referenced: usize,
    n_face_components: usize,
}

// What a mesh computes from its connectivity is defined here, beside the
// connectivity, so `mesh.rs` does not import this module.
impl TriMesh {
    /// The mesh's topology (edges, adjacency, boundary, components).
    pub fn topology(&self) -> Topology {
        Topology::new(self)
    }

    /// Mean length of the mesh's edges, each edge counted once.
    pub fn mean_edge_length(&self) -> f64 {
        mean_edge_length(self.positions(), &Topology::new(self).edges)
    }
}

impl Topology {
    /// Compute the connectivity of `mesh`.
    pub fn new(mesh: &TriMesh) -> Self {
        let n = mesh.n_vertices();
        let faces = mesh.faces();
        // (a, b, face, corner) for every face edge with a < b.
        let mut half: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * faces.len());
        for (f, t) in faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                half.push((a.min(b), a.max(b), f as u32, k as u8));
            }
        }
        half.sort_unstable();
        let mut edges: Vec<[u32; 2]> = Vec::with_capacity(half.len() / 2 + 1);
        let mut face_edges = vec![[0u32; 3]; faces.len()];
        let mut edge_of_half = Vec::with_capacity(half.len());
        for h in &half {
            if edges.last() != Some(&[h.0, h.1]) {
                edges.push([h.0, h.1]);
            }
            let e = (edges.len() - 1) as u32;
            face_edges[h.2 as usize][h.3 as usize] = e;
            edge_of_half.push(e);
        }
        let edge_faces = Csr::from_pairs(
            edges.len(),
            half.iter().zip(&edge_of_half).map(|(h, &e)| (e, h.2)),
        );
        let vertex_neighbors = Csr::from_pairs(
            n,
            edges
                .iter()
                .flat_map(|e| [(e[0], e[1]), (e[1], e[0])].into_iter()),
        );
        // Neighbours arrive sorted for the a<b direction but not for b>a; sort rows.
        let (vertex_neighbors, vertex_edges) = sorted_neighbors(n, &edges, vertex_neighbors);
        let vertex_faces = Csr::from_pairs(
            n,
            faces
                .iter()
                .enumerate()
                .flat_map(|(f, t)| t.iter().map(move |&v| (v, f as u32))),
        );

        let mut face_neighbors = vec![[NONE; 3]; faces.len()];
        for (f, fe) in face_edges.iter().enumerate() {
            for k in 0..3 {
                let ef = edge_faces.row(fe[k] as usize);
                if ef.len() == 2 {
                    face_neighbors[f][k] = if ef[0] as usize == f { ef[1] } else { ef[0] };
                }
            }
        }

        let (component_of, n_components) = components(n, &vertex_neighbors);
        let n_referenced = (0..n).filter(|&v| !vertex_faces.row(v).is_empty()).count();
        let n_isolated = n - n_referenced;
        let manifold = manifold_report(faces, &edges, &face_edges, &edge_faces, &vertex_faces);
        let boundary_loops = boundary_loops(n, faces, &face_edges, &edge_faces);
        Self {
            edges,
            face_edges,
            edge_faces,
            vertex_neighbors,
            vertex_edges,
            vertex_faces,
            face_neighbors,
            component_of,
            n_components,
            boundary_loops,
            manifold,
            n_referenced,
            n_face_components: n_components - n_isolated,
        }
    }

    /// Number of unique edges.
    pub fn n_edges(&self) -> usize {
        self.edges.len()
    }

    /// The face across edge `k` (corners `k`, `k + 1`) of face `f`, if exactly one.
    pub fn face_neighbor(&self, f: FaceId, k: usize) -> Option<FaceId> {
        let g = self.face_neighbors[f.idx()][k];
        (g != NONE).then_some(FaceId(g))
    }

    /// Edges with a single incident face.
    pub fn n_boundary_edges(&self) -> usize {
        (0..self.edges.len())
            .filter(|&e| self.edge_faces.row(e).len() == 1)
            .count()
    }

    /// Closed boundary loops, each a cycle of vertices in the orientation of its faces.
    pub fn boundary_loops(&self) -> &[Vec<u32>] {
        &self.boundary_loops
    }

    /// Whether each vertex lies on a boundary loop.
    pub fn boundary_vertices(&self) -> Vec<bool> {
        let mut on = vec![false; self.component_of.len()];
        for l in &self.boundary_loops {
            for &v in l {
                on[v as usize] = true;
            }
        }
        on
    }

    /// Component label of every vertex (`0..n_components`); an isolated vertex is a
    /// component of its own.
    pub fn component_of(&self) -> &[u32] {
        &self.component_of
    }

    /// Number of connected components, counting isolated vertices.
    pub fn n_components(&self) -> usize {
        self.n_components
    }

    /// Number of connected components that contain faces.
    pub fn n_surface_components(&self) -> usize {
        self.n_face_components
    }

    /// Vertices referenced by no face.
    pub fn n_isolated_vertices(&self) -> usize {
        self.component_of.len() - self.n_referenced
    }

    /// Where the mesh fails to be a manifold.
    pub fn manifold(&self) -> &ManifoldReport {
        &self.manifold
    }

    /// Euler characteristic `V - E + F` over the vertices that belong to faces.
    pub fn euler_characteristic(&self) -> i64 {
        self.n_referenced as i64 - self.edges.len() as i64 + self.face_edges.len() as i64
    }

    /// Total genus `sum_c g_c` from `chi = sum_c (2 - 2 g_c - b_c)`, for a
    /// consistently oriented manifold; `None` otherwise.
    pub fn genus(&self) -> Option<i64> {
        if !self.manifold.is_oriented_manifold() {
            return None;
        }
        let twice = 2 * self.n_face_components as i64
            - self.euler_characteristic()
            - self.boundary_loops.len() as i64;
        (twice >= 0 && twice % 2 == 0).then_some(twice / 2)
    }
}

fn sorted_neighbors(n: usize, edges: &[[u32; 2]], nb: Csr) -> (Csr, Csr) {
    let mut items = nb.items.clone();
    let mut edge_items = vec![0u32; items.len()];
    for v in 0..n {
        let (s, e) = (nb.offsets[v] as usize, nb.offsets[v + 1] as usize);
        items[s..e].sort_unstable();
        for i in s..e {
            let w = items[i];
            let key = [v.min(w as usize) as u32, v.max(w as usize) as u32];
            // edges is sorted, so the edge id is found by binary search.
            edge_items[i] = edges.binary_search(&key).map(|x| x as u32).unwrap_or(NONE);
        }
    }
    (
        Csr {
            offsets: nb.offsets.clone(),
            items,
        },
        Csr {
            offsets: nb.offsets,
            items: edge_items,
        },
    )
}

fn components(n: usize, nb: &Csr) -> (Vec<u32>, usize) {
    let mut label = vec![NONE; n];
    let mut count = 0u32;
    let mut stack = Vec::new();
    for s in 0..n {
        if label[s] != NONE {
            continue;
        }
        label[s] = count;
        stack.push(s as u32);
        while let Some(v) = stack.pop() {
            for &w in nb.row(v as usize) {
                if label[w as usize] == NONE {
                    label[w as usize] = count;
                    stack.push(w);
                }
            }
        }
        count += 1;
    }
    (label, count as usize)
}

fn manifold_report(
    faces: &[[u32; 3]],
    edges: &[[u32; 2]],
    face_edges: &[[u32; 3]],
    edge_faces: &Csr,
    vertex_faces: &Csr,
) -> ManifoldReport {
    let mut r = ManifoldReport::default();
    for (e, ab) in edges.iter().enumerate() {
        let fs = edge_faces.row(e);
        if fs.len() > 2 {
            r.non_manifold_edges.push(e as u32);
        } else if fs.len() == 2 {
            let dir = |f: u32| {
                let t = faces[f as usize];
                (0..3).any(|k| t[k] == ab[0] && t[(k + 1) % 3] == ab[1])
            };
            if dir(fs[0]) == dir(fs[1]) {
                r.inconsistent_edges.push(e as u32);
            }
        }
    }
    // A vertex is manifold when its faces form one fan: faces linked through the
    // edges that contain the vertex make one connected group.
    let mut parent: Vec<usize> = Vec::new();
    for v in 0..vertex_faces.rows() {
        let fs = vertex_faces.row(v);
        if fs.len() < 2 {
            continue;
        }
        parent.clear();
        parent.extend(0..fs.len());
        fn find(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for (i, &f) in fs.iter().enumerate() {
            let t = faces[f as usize];
            for k in 0..3 {
                if t[k] as usize != v && t[(k + 1) % 3] as usize != v {
                    continue;
                }
                for &g in edge_faces.row(face_edges[f as usize][k] as usize) {
                    if let Some(j) = fs.iter().position(|&x| x == g) {
                        let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                        parent[a] = b;
                    }
                }
            }
        }
        let root = find(&mut parent, 0);
        if (1..fs.len()).any(|i| find(&mut parent, i) != root) {
            r.non_manifold_vertices.push(v as u32);
        }
    }
    r
}

fn boundary_loops(
    n: usize,
    faces: &[[u32; 3]],
    face_edges: &[[u32; 3]],
    edge_faces: &Csr,
) -> Vec<Vec<u32>> {
    // Directed boundary half-edges a -> b, in the orientation of their face.
    let mut out: Vec<(u32, u32)> = Vec::new();
    for (f, t) in faces.iter().enumerate() {
        for k in 0..3 {
            if edge_faces.row(face_edges[f][k] as usize).len() == 1 {
                out.push((t[k], t[(k + 1) % 3]));
            }
        }
    }
    let next = Csr::from_pairs(n, out.iter().copied());
    let mut used = vec![false; next.len()];
    let mut loops = Vec::new();
    for start in 0..next.len() {
        if used[start] {
            continue;
        }
        // Find the source vertex of half-edge `start`.
        let src = next.offsets.partition_point(|&o| o as usize <= start) - 1;
        let mut lp = vec![src as u32];
        used[start] = true;
        let mut cur = next.items[start];
        let mut guard = 0usize;
        while cur as usize != src && guard <= next.len() {
            guard += 1;
            lp.push(cur);
            let row_start = next.offsets[cur as usize] as usize;
            let row = next.row(cur as usize);
            match (0..row.len()).find(|&i| !used[row_start + i]) {
                Some(i) => {
                    used[row_start + i] = true;
                    cur = row[i];
                }
                None => break,
            }
        }
        loops.push(lp);
    }
    loops
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn tetrahedron_is_closed_genus_zero() {
        let m = shapes::tetrahedron();
        let t = m.topology();
        assert_eq!(t.n_edges(), 6);
        assert_eq!(t.euler_characteristic(), 2);
        assert!(t.boundary_loops().is_empty());
        assert_eq!(t.genus(), Some(0));
        assert_eq!(t.n_components(), 1);
        for v in 0..4 {
            assert_eq!(t.vertex_neighbors.row(v).len(), 3);
            assert_eq!(t.vertex_faces.row(v).len(), 3);
        }
        for f in 0..4 {
            for k in 0..3 {
                assert!(t.face_neighbor(FaceId(f), k).is_some());
            }
        }
    }

    #[test]
    fn grid_has_one_boundary_loop() {
        let m = shapes::grid(4, 3, 1.0);
        let t = m.topology();
        assert_eq!(t.boundary_loops().len(), 1);
        assert_eq!(t.boundary_loops()[0].len(), 2 * (4 + 3));
        assert_eq!(t.genus(), Some(0));
        assert_eq!(t.euler_characteristic(), 1);
        assert_eq!(t.n_boundary_edges(), 14);
    }

    #[test]
    fn torus_has_genus_one() {
        let m = shapes::torus(12, 8, 2.0, 0.7);
        let t = m.topology();
        assert_eq!(t.euler_characteristic(), 0);
        assert_eq!(t.genus(), Some(1));
        assert!(t.manifold().is_oriented_manifold());
    }

    #[test]
    fn detects_pinch_fin_and_flips() {
        // Two triangles sharing only vertex 0: a pinched vertex.
        let p = vec![
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
        ];
        let m = TriMesh::new(p.clone(), vec![[0, 1, 2], [0, 3, 4]]).unwrap();
        let t = m.topology();
        assert_eq!(t.manifold().non_manifold_vertices, vec![0]);
        assert_eq!(t.n_components(), 1);
        // Three triangles on one edge: a fin.
        let m = TriMesh::new(p.clone(), vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]).unwrap();
        assert_eq!(m.topology().manifold().non_manifold_edges.len(), 1);
        assert_eq!(m.topology().genus(), None);
        // Two triangles with opposite orientation across their shared edge.
        let m = TriMesh::new(p, vec![[0, 1, 2], [0, 1, 4]]).unwrap();
        assert_eq!(m.topology().manifold().inconsistent_edges.len(), 1);
    }

    #[test]
    fn counts_components_and_isolated_vertices() {
        let a = shapes::tetrahedron();
        let mut p = a.positions().to_vec();
        p.extend(a.positions().iter().map(|q| [q[0] + 5.0, q[1], q[2]]));
        p.push([9.0, 9.0, 9.0]);
        let mut f = a.faces().to_vec();
        f.extend(a.faces().iter().map(|t| t.map(|v| v + 4)));
        let m = TriMesh::new(p, f).unwrap();
        let t = m.topology();
        assert_eq!(t.n_components(), 3);
        assert_eq!(t.n_surface_components(), 2);
        assert_eq!(t.n_isolated_vertices(), 1);
        assert_eq!(t.genus(), Some(0));
        assert_eq!(t.euler_characteristic(), 4);
    }
}
