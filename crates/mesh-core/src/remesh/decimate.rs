//! Decimation by edge collapse, then tangential relaxation on the original
//! surface: a coarser triangulation of the same surface, with fairly even
//! triangles.
//!
//! 1. Collapse the shortest edge first (lengths optionally jittered by up to
//!    10%, so that a seed gives its own triangulation). A collapse moves the
//!    surviving vertex to the edge's midpoint (to the boundary vertex when one
//!    end is on the boundary) and is refused when it would break the link
//!    condition (pinch the surface), flip or flatten a face, leave a vertex
//!    with fewer than three faces or run two boundaries together.
//! 2. Relax: rounds of tangential smoothing (each interior vertex moves to
//!    its neighbours' centroid within its tangent plane), each followed by
//!    projection onto the original surface; a move that would flip a face is
//!    undone. Boundary vertices stay on the boundary.
//!
//! Used by the dataset's sampling class and by GMDS's coarse target. Cost
//! `O(E log E)` for the collapses, `O(V)` per relaxation round.

use crate::error::Result;
use crate::geometry::{self, Vec3};
use crate::remesh::surface::Projector;
use crate::{Topology, TriMesh};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A decimated mesh and, for each of its vertices, the nearest vertex of the
/// original.
#[derive(Clone, Debug)]
pub struct Decimation {
    /// The coarse mesh.
    pub mesh: TriMesh,
    /// Nearest original vertex of each coarse vertex.
    pub origin: Vec<u32>,
}

struct Decimator {
    pos: Vec<Vec3>,
    faces: Vec<[u32; 3]>,
    face_alive: Vec<bool>,
    vf: Vec<Vec<u32>>,
    boundary: Vec<bool>,
    version: Vec<u32>,
    alive: usize,
    /// Lengths are queued in steps of `grid` (0: exact), ties going to the
    /// lower vertex ids.
    grid: f64,
}

impl Decimator {
    fn neighbors(&self, u: u32) -> Vec<u32> {
        let mut n: Vec<u32> = self.vf[u as usize]
            .iter()
            .flat_map(|&f| self.faces[f as usize])
            .filter(|&w| w != u)
            .collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    fn normal(a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
        geometry::cross(geometry::sub(b, a), geometry::sub(c, a))
    }

    /// Try to collapse `v` into `u`; true when done.
    fn collapse(&mut self, u: u32, v: u32) -> bool {
        let shared: Vec<u32> = self.vf[u as usize]
            .iter()
            .copied()
            .filter(|&f| self.faces[f as usize].contains(&v))
            .collect();
        if shared.is_empty() || shared.len() > 2 {
            return false;
        }
        let boundary_edge = shared.len() == 1;
        let (bu, bv) = (self.boundary[u as usize], self.boundary[v as usize]);
        if bu && bv && !boundary_edge {
            return false;
        }
        let opposite: Vec<u32> = shared
            .iter()
            .map(|&f| {
                self.faces[f as usize]
                    .iter()
                    .copied()
                    .find(|&w| w != u && w != v)
                    .unwrap_or(u)
            })
            .collect();
        // Link condition: the common neighbours are exactly the opposite vertices.
        let nu = self.neighbors(u);
        let nv = self.neighbors(v);
        let common = nu.iter().filter(|w| nv.binary_search(w).is_ok()).count();
        if common != opposite.len() {
            return false;
        }
        for &o in &opposite {
            let faces_at_o = self.vf[o as usize].len();
            let min = if self.boundary[o as usize] { 2 } else { 4 };
            if faces_at_o < min || (boundary_edge && self.boundary[o as usize]) {
                return false;
            }
        }
        let p = match (bu, bv) {
            (true, false) => self.pos[u as usize],
            (false, true) => self.pos[v as usize],
            _ => geometry::scale(
                geometry::add(self.pos[u as usize], self.pos[v as usize]),
                0.5,
            ),
        };
        // No face around u or v may flip or flatten.
        for &f in self.vf[u as usize].iter().chain(&self.vf[v as usize]) {
            if shared.contains(&f) {
                continue;
            }
            let t = self.faces[f as usize];
            let before = t.map(|w| self.pos[w as usize]);
            let after = t.map(|w| {
                if w == u || w == v {
                    p
                } else {
                    self.pos[w as usize]
                }
            });
            let n0 = Self::normal(before[0], before[1], before[2]);
            let n1 = Self::normal(after[0], after[1], after[2]);
            let (l0, l1) = (geometry::norm(n0), geometry::norm(n1));
            if l1 <= 1e-3 * l0 || geometry::dot(n0, n1) < 0.5 * l0 * l1 {
                return false;
            }
        }
        for &f in &shared {
            self.face_alive[f as usize] = false;
            for w in self.faces[f as usize] {
                self.vf[w as usize].retain(|&g| g != f);
            }
        }
        let moved = std::mem::take(&mut self.vf[v as usize]);
        for &f in &moved {
            for w in self.faces[f as usize].iter_mut() {
                if *w == v {
                    *w = u;
                }
            }
        }
        self.vf[u as usize].extend(moved);
        self.pos[u as usize] = p;
        self.boundary[u as usize] = bu || bv;
        self.version[u as usize] += 1;
        self.version[v as usize] += 1;
        self.alive -= 1;
        true
    }
}

/// Min-heap of (jittered length, u, v, version of u, version of v); a
/// positive f64's bits order like the number.
type EdgeHeap = BinaryHeap<Reverse<(u64, u32, u32, u32, u32)>>;

/// Queue the edge `uv`, its length jittered by `jitter` in [0, 1) times 10%.
fn push_edge(d: &Decimator, heap: &mut EdgeHeap, u: u32, v: u32, jitter: f64) {
    let l = geometry::dist(d.pos[u as usize], d.pos[v as usize]) * (1.0 + 0.1 * jitter);
    let key = if d.grid > 0.0 {
        (l / d.grid).round() as u64
    } else {
        l.to_bits()
    };
    heap.push(Reverse((
        key,
        u,
        v,
        d.version[u as usize],
        d.version[v as usize],
    )));
}

/// Decimate `mesh` (with its topology `topo`) to about `target` vertices
/// (fewer collapses when no more are allowed), then relax for `relax_rounds`
/// rounds. `jitter` gives each queued edge a number in `[0, 1)` that
/// lengthens it by up to 10% (`|| 0.0` for none).
pub fn decimate(
    mesh: &TriMesh,
    topo: &Topology,
    target: usize,
    relax_rounds: usize,
    jitter: &mut dyn FnMut() -> f64,
) -> Result<Decimation> {
    decimate_within(mesh, topo, target, relax_rounds, jitter, 0.0)
}

/// [`decimate`] with edge lengths queued in steps of `margin` mean edge
/// lengths, each step's edges collapsed in vertex order: on a
/// mirror-symmetric mesh the two sides' edges differ by rounding alone,
/// and with a step well above it (`sampling::TIE_MARGIN`) the order
/// follows the shape, but for the rare length that lies within the
/// rounding of a step's edge.
pub fn decimate_within(
    mesh: &TriMesh,
    topo: &Topology,
    target: usize,
    relax_rounds: usize,
    jitter: &mut dyn FnMut() -> f64,
    margin: f64,
) -> Result<Decimation> {
    let n = mesh.n_vertices();
    let boundary = topo.boundary_vertices();
    let mut vf = vec![Vec::new(); n];
    for (f, t) in mesh.faces().iter().enumerate() {
        for &v in t {
            vf[v as usize].push(f as u32);
        }
    }
    let mut d = Decimator {
        pos: mesh.positions().to_vec(),
        faces: mesh.faces().to_vec(),
        face_alive: vec![true; mesh.n_faces()],
        vf,
        boundary,
        version: vec![0; n],
        alive: n,
        grid: margin.max(0.0) * crate::mesh::mean_edge_length(mesh.positions(), &topo.edges),
    };
    let mut heap = EdgeHeap::new();
    for e in &topo.edges {
        push_edge(&d, &mut heap, e[0], e[1], jitter());
    }
    while d.alive > target {
        let Some(Reverse((_, u, v, vu, vv))) = heap.pop() else {
            break;
        };
        if d.version[u as usize] != vu || d.version[v as usize] != vv {
            continue;
        }
        // Keep the boundary vertex if there is one, else the endpoint with more
        // faces (either way the position is decided in `collapse`).
        let (keep, gone) = if d.boundary[v as usize] && !d.boundary[u as usize] {
            (v, u)
        } else {
            (u, v)
        };
        if d.collapse(keep, gone) {
            for w in d.neighbors(keep) {
                push_edge(&d, &mut heap, keep, w, jitter());
            }
        }
    }
    // Compact.
    let mut id = vec![u32::MAX; n];
    let mut pos = Vec::with_capacity(d.alive);
    let mut is_boundary = Vec::with_capacity(d.alive);
    let mut faces = Vec::new();
    for (f, t) in d.faces.iter().enumerate() {
        if !d.face_alive[f] {
            continue;
        }
        let mut nt = [0; 3];
        for (c, &v) in t.iter().enumerate() {
            if id[v as usize] == u32::MAX {
                id[v as usize] = pos.len() as u32;
                pos.push(d.pos[v as usize]);
                is_boundary.push(d.boundary[v as usize]);
            }
            nt[c] = id[v as usize];
        }
        faces.push(nt);
    }
    let mut coarse = TriMesh::new(pos, faces)?;
    let coarse_topo = coarse.topology();
    let projector = Projector::new(mesh, topo);
    let neighbors = &coarse_topo.vertex_neighbors;
    for _ in 0..relax_rounds {
        let normals = coarse.vertex_normals();
        let old = coarse.positions().to_vec();
        let mut new = old.clone();
        for v in 0..old.len() {
            if is_boundary[v] {
                continue;
            }
            let nb = neighbors.row(v);
            let mut c = [0.0; 3];
            for &w in nb {
                c = geometry::add(c, old[w as usize]);
            }
            let c = geometry::scale(c, 1.0 / nb.len() as f64);
            let delta = geometry::sub(c, old[v]);
            let nrm = normals[v];
            let tangential = geometry::sub(delta, geometry::scale(nrm, geometry::dot(delta, nrm)));
            new[v] = projector.project(geometry::add(old[v], tangential));
        }
        // Undo the moves that would flip a face.
        for t in coarse.faces() {
            let n0 = Decimator::normal(old[t[0] as usize], old[t[1] as usize], old[t[2] as usize]);
            let n1 = Decimator::normal(new[t[0] as usize], new[t[1] as usize], new[t[2] as usize]);
            if geometry::dot(n0, n1) <= 0.0 {
                for &v in t {
                    new[v as usize] = old[v as usize];
                }
            }
        }
        coarse = coarse.with_positions(new)?;
    }
    let origin = coarse
        .positions()
        .iter()
        .map(|&p| projector.nearest_vertex(p))
        .collect();
    Ok(Decimation {
        mesh: coarse,
        origin,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn a_decimated_sphere_keeps_its_surface_and_topology() {
        let m = shapes::icosphere(4, 1.0);
        let t = m.topology();
        let d = decimate(&m, &t, 300, 3, &mut || 0.0).unwrap();
        let n = d.mesh.n_vertices();
        assert!((290..=310).contains(&n), "{n} vertices");
        let dt = d.mesh.topology();
        assert!(dt.manifold().is_manifold());
        assert_eq!(dt.euler_characteristic(), 2);
        // Every vertex lies on the original surface (radius 1 up to the
        // original's chordal error), and its origin is a nearby vertex.
        for (v, p) in d.mesh.positions().iter().enumerate() {
            let r = geometry::norm(*p);
            assert!((r - 1.0).abs() < 0.01, "{r}");
            let o = m.positions()[d.origin[v] as usize];
            assert!(geometry::dist(*p, o) < 0.1);
        }
        // Relaxation keeps triangles fair: no angle below 10 degrees.
        let min = d
            .mesh
            .min_angles()
            .iter()
            .fold(f64::INFINITY, |a, &b| a.min(b));
        assert!(min > 10f64.to_radians(), "{}", min.to_degrees());
    }

    #[test]
    fn within_a_margin_a_jittered_copy_collapses_as_the_mesh_does() {
        // The icosphere's edges come in lengths equal up to rounding; moved
        // by 1e-9 mean edge lengths, the exact order follows the move, the
        // order within a margin does not.
        let m = shapes::icosphere(3, 1.0);
        let t = m.topology();
        let h = m.mean_edge_length();
        let mut z: u64 = 2010;
        let moved: Vec<Vec3> = m
            .positions()
            .iter()
            .map(|p| {
                p.map(|x| {
                    z = z.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                    x + ((z >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2e-9 * h
                })
            })
            .collect();
        let jittered = m.with_positions(moved).unwrap();
        let origins = |mesh: &TriMesh, margin: f64| {
            decimate_within(mesh, &t, 200, 0, &mut || 0.0, margin)
                .unwrap()
                .origin
        };
        use crate::sampling::TIE_MARGIN;
        let differ = |margin: f64| {
            let (a, b) = (origins(&m, margin), origins(&jittered, margin));
            a.iter().zip(&b).filter(|(x, y)| x != y).count()
        };
        // A length within the jitter of a step of the grid can still flip,
        // so a few late collapses may differ (5 of 200 here, 198 exactly).
        let (exact, within) = (differ(0.0), differ(TIE_MARGIN));
        assert!(
            within * 10 <= exact,
            "{within} of 200 differ within the margin, {exact} exactly"
        );
    }
}
