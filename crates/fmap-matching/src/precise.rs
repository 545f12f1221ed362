//! Vertex-to-point ("precise") maps (Ezuz and Ben-Chen, Deblurring and
//! denoising of maps between shapes, SGP 2017): each vertex `y` of Y goes to
//! the point of X's *surface*, not vertex, whose embedding is nearest its
//! own. X's embedding `Q = Phi_X C^T` is extended linearly over each
//! triangle, so the image of `y` is
//!
//! `argmin over faces f = (a, b, c), s, t >= 0, s + t <= 1 of
//!  |P(y) - Q(a) - s (Q(b) - Q(a)) - t (Q(c) - Q(a))|^2`,
//!
//! a face and barycentric coordinates `(1 - s - t, s, t)`. Only the faces
//! around the current vertex image are tested (those within `rings` vertex
//! rings of it), so the cost per vertex is that of the dot products of
//! `P(y)` with the embeddings of the corners of those faces, `O(c K)`.
//!
//! Per face the problem is a 2-d quadratic on a triangle: the unconstrained
//! minimum if it lies inside, else the best of the three edges (each a
//! clamped 1-d minimum). Everything is written with the dot products of the
//! corners' embeddings, precomputed once per face for a `C`.

use faer::{Mat, MatRef};
use mesh_core::{Correspondence, Density, FaceId, SurfacePoint, Topology, TriMesh, VertexId};
use rayon::prelude::*;

/// How near, relative to its norm, Y's embedding of a vertex must come to a
/// vertex of X's for the two to be the same point. Two eigenbases computed
/// apart agree only to the eigensolver's accuracy: on permuted copies of the
/// creatures a vertex's embedding and its copy's differ by 1.2e-8 of the
/// norm at most, which moves the projection up to 2.5e-5 of a barycentric
/// weight off the vertex (embedded edges are 2e-4 to 5e-2 of the norm). The
/// threshold lies two orders of magnitude from both.
pub const SAME_EMBEDDING: f64 = 1e-6;

/// The dot products of one face's corners' embeddings: `aa, ab, ac, bb, bc, cc`.
#[derive(Clone, Copy, Debug)]
struct Gram([f64; 6]);

/// X's embedding with what the projection needs of its faces.
pub struct EmbeddedSurface<'a> {
    /// `nx x k` row-major embedding of X's vertices.
    q: &'a [f64],
    k: usize,
    faces: &'a [[u32; 3]],
    gram: Vec<Gram>,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl<'a> EmbeddedSurface<'a> {
    /// The faces of `mesh` over the embedding `q` (`n x k`, row-major).
    pub fn new(mesh: &'a TriMesh, q: &'a [f64], k: usize) -> Self {
        let row = |v: u32| &q[v as usize * k..(v as usize + 1) * k];
        let gram = mesh
            .faces()
            .par_iter()
            .map(|f| {
                let (a, b, c) = (row(f[0]), row(f[1]), row(f[2]));
                Gram([
                    dot(a, a),
                    dot(a, b),
                    dot(a, c),
                    dot(b, b),
                    dot(b, c),
                    dot(c, c),
                ])
            })
            .collect();
        Self {
            q,
            k,
            faces: mesh.faces(),
            gram,
        }
    }

    fn row(&self, v: u32) -> &[f64] {
        &self.q[v as usize * self.k..(v as usize + 1) * self.k]
    }

    /// The closest point of face `f` to the point `p` whose dot products
    /// with the corners are `pa, pb, pc` and whose squared norm is `pp`:
    /// its squared distance and `(s, t)`.
    fn closest_on_face(&self, f: usize, pp: f64, [pa, pb, pc]: [f64; 3]) -> (f64, [f64; 2]) {
        let [aa, ab, ac, bb, bc, cc] = self.gram[f].0;
        // With u = b - a, v = c - a, r = p - a.
        let uu = bb - 2.0 * ab + aa;
        let vv = cc - 2.0 * ac + aa;
        let uv = bc - ab - ac + aa;
        let ur = pb - pa - ab + aa;
        let vr = pc - pa - ac + aa;
        let rr = pp - 2.0 * pa + aa;
        let value = |s: f64, t: f64| {
            rr - 2.0 * s * ur - 2.0 * t * vr + s * s * uu + 2.0 * s * t * uv + t * t * vv
        };
        let det = uu * vv - uv * uv;
        if det > 1e-14 * (uu * vv).max(1e-300) {
            let s = (ur * vv - vr * uv) / det;
            let t = (vr * uu - ur * uv) / det;
            if s >= 0.0 && t >= 0.0 && s + t <= 1.0 {
                return (value(s, t).max(0.0), [s, t]);
            }
        }
        // The edges: a-b (t = 0), a-c (s = 0), b-c (s + t = 1).
        let clamp = |x: f64| {
            if x.is_finite() {
                x.clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let s_ab = clamp(ur / uu);
        let t_ac = clamp(vr / vv);
        // On b-c: s = 1 - w, t = w; d/dw of the value is zero at
        // w = (vr - ur + uu - uv) / (uu + vv - 2 uv).
        let w_bc = clamp((vr - ur + uu - uv) / (uu + vv - 2.0 * uv));
        let candidates = [[s_ab, 0.0], [0.0, t_ac], [1.0 - w_bc, w_bc]];
        let mut best = (f64::INFINITY, [0.0, 0.0]);
        for st in candidates {
            let d = value(st[0], st[1]);
            if d < best.0 {
                best = (d, st);
            }
        }
        (best.0.max(0.0), best.1)
    }

    /// The closest surface point to `p` among `faces`; a point whose
    /// heaviest corner's embedding is `p` itself, to within
    /// [`SAME_EMBEDDING`], is that corner exactly.
    fn closest(&self, p: &[f64], faces: &[u32]) -> Option<(f64, SurfacePoint)> {
        let (d, point) = self.closest_on_faces(p, faces)?;
        let SurfacePoint::Face { face, bary } = point else {
            return Some((d, point));
        };
        let heaviest = (0..3).max_by(|&a, &b| bary[a].total_cmp(&bary[b]))?;
        let corner = self.row(self.faces[face.0 as usize][heaviest]);
        let gap: f64 = p.iter().zip(corner).map(|(a, b)| (a - b) * (a - b)).sum();
        if gap <= SAME_EMBEDDING * SAME_EMBEDDING * dot(p, p) {
            let mut unit = [0.0; 3];
            unit[heaviest] = 1.0;
            return Some((gap, SurfacePoint::Face { face, bary: unit }));
        }
        Some((d, point))
    }

    /// The closest surface point to `p` among `faces`, as the projection
    /// finds it.
    fn closest_on_faces(&self, p: &[f64], faces: &[u32]) -> Option<(f64, SurfacePoint)> {
        let pp = dot(p, p);
        let mut best: Option<(f64, SurfacePoint)> = None;
        for &f in faces {
            let corners = self.faces[f as usize];
            let pd = corners.map(|v| dot(p, self.row(v)));
            let (d, [s, t]) = self.closest_on_face(f as usize, pp, pd);
            if best.as_ref().is_none_or(|b| d < b.0) {
                let point = SurfacePoint::Face {
                    face: FaceId(f),
                    bary: [(1.0 - s - t).max(0.0), s, t],
                };
                best = Some((d, point));
            }
        }
        best
    }
}

/// The faces within `rings` vertex rings of `v` (those of the vertices at
/// most `rings - 1` edges from it), sorted.
fn faces_around(topo: &Topology, v: u32, rings: usize) -> Vec<u32> {
    let mut verts = vec![v];
    let mut frontier = vec![v];
    for _ in 1..rings {
        let mut next = Vec::new();
        for &u in &frontier {
            for &w in topo.vertex_neighbors.row(u as usize) {
                if !verts.contains(&w) {
                    verts.push(w);
                    next.push(w);
                }
            }
        }
        frontier = next;
    }
    let mut faces: Vec<u32> = verts
        .iter()
        .flat_map(|&u| topo.vertex_faces.row(u as usize).iter().copied())
        .collect();
    faces.sort_unstable();
    faces.dedup();
    faces
}

/// Every vertex of Y (embedding `py`, `ny x k` row-major) to its closest
/// point on X's embedded surface among the faces within `rings` rings of its
/// vertex image `map[y]`. A vertex whose image has no face keeps its vertex.
pub fn precise_map(
    surface: &EmbeddedSurface<'_>,
    topo: &Topology,
    py: &[f64],
    map: &[u32],
    rings: usize,
) -> Vec<SurfacePoint> {
    let k = surface.k;
    map.par_iter()
        .enumerate()
        .map(|(y, &x)| {
            let faces = faces_around(topo, x, rings.max(1));
            surface
                .closest(&py[y * k..(y + 1) * k], &faces)
                .map_or(SurfacePoint::Vertex(VertexId(x)), |(_, p)| p)
        })
        .collect()
}

/// The rows of `phi` (X's basis) at surface points of X: a vertex's row, or
/// on a face the barycentric mix of its corners' rows (the basis extended
/// linearly, as the projection sees it).
pub fn basis_at(phi: MatRef<'_, f64>, faces: &[[u32; 3]], points: &[SurfacePoint]) -> Mat<f64> {
    Mat::from_fn(points.len(), phi.ncols(), |v, j| match points[v] {
        SurfacePoint::Vertex(u) => phi[(u.idx(), j)],
        SurfacePoint::Face { face, bary } => {
            let f = faces[face.0 as usize];
            (0..3).map(|i| bary[i] * phi[(f[i] as usize, j)]).sum()
        }
    })
}

/// The corner of a surface point with the largest weight.
fn nearest_corner(faces: &[[u32; 3]], point: &SurfacePoint) -> u32 {
    match *point {
        SurfacePoint::Vertex(u) => u.0,
        SurfacePoint::Face { face, bary } => {
            let i = (0..3)
                .max_by(|&a, &b| bary[a].total_cmp(&bary[b]))
                .unwrap_or(0);
            faces[face.0 as usize][i]
        }
    }
}

/// What the alternation of [`deblurred_map`] needs of the pair.
pub struct Pair<'a> {
    /// X's mesh and its topology.
    pub null: &'a TriMesh,
    /// See `null`.
    pub topo: &'a Topology,
    /// X's basis (`nx x K`).
    pub phi_x: MatRef<'a, f64>,
    /// Y's basis (`ny x K`).
    pub phi_y: MatRef<'a, f64>,
    /// Y's lumped mass.
    pub mass_y: &'a [f64],
}

/// The functional map `C = Phi_Y^T M_Y Phi_X[T]` (`k x k`) of the vertex map
/// `map`, in double precision. The dense rounds pull back in single
/// precision, which leaves `C` some 1e-7 off: enough to move a point that
/// should sit on a vertex a millionth of a barycentric weight into a face.
pub fn pull_back(pair: &Pair<'_>, map: &[u32], k: usize) -> Mat<f64> {
    let pulled = Mat::from_fn(map.len(), k, |v, j| pair.phi_x[(map[v] as usize, j)]);
    weighted_y(pair, k).transpose() * pulled
}

/// `M_Y Phi_Y` at size `k`, the left factor of every pull-back.
fn weighted_y(pair: &Pair<'_>, k: usize) -> Mat<f64> {
    let py = pair.phi_y.subcols(0, k);
    Mat::from_fn(py.nrows(), k, |v, i| py[(v, i)] * pair.mass_y[v])
}

/// The vertex-to-point map of `c` (`K x K`) from the vertex map `map`,
/// alternated `rounds` times with the functional map: after each projection
/// `C` becomes the points' pull-back `Phi_Y^T M_Y Phi_X[P]` (X's basis at
/// the points, [`basis_at`]) and each point's heaviest corner the next
/// search centre, as Ezuz and Ben-Chen alternate the point map and the
/// functional map. Returns the points and the last `C`.
pub fn deblurred_map(
    pair: &Pair<'_>,
    mut c: Mat<f64>,
    mut map: Vec<u32>,
    rings: usize,
    rounds: usize,
) -> (Vec<SurfacePoint>, Mat<f64>) {
    let k = c.nrows();
    let (px, py) = (pair.phi_x.subcols(0, k), pair.phi_y.subcols(0, k));
    let py_rows = crate::rows_of(py);
    let weighted = weighted_y(pair, k);
    let faces = pair.null.faces();
    let mut points = Vec::new();
    for round in 0..rounds.max(1) {
        let q = crate::rows_of((px * c.transpose()).as_ref());
        let surface = EmbeddedSurface::new(pair.null, &q, k);
        points = precise_map(&surface, pair.topo, &py_rows, &map, rings);
        if round + 1 < rounds {
            c = weighted.transpose() * basis_at(px, faces, &points);
            for (m, point) in map.iter_mut().zip(&points) {
                *m = nearest_corner(faces, point);
            }
        }
    }
    (points, c)
}

/// A dense correspondence from one point of X per vertex of Y, in order.
pub fn dense_correspondence(points: Vec<SurfacePoint>) -> Correspondence {
    Correspondence {
        pairs: points
            .into_iter()
            .enumerate()
            .map(|(v, p)| (SurfacePoint::Vertex(VertexId(v as u32)), p))
            .collect(),
        density: Density::Dense,
        diagnostics: vec![],
        reported_seconds: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;

    /// The mesh's own positions as its embedding (k = 3).
    fn positions(mesh: &TriMesh) -> Vec<f64> {
        mesh.positions()
            .iter()
            .flat_map(|p| p.iter().copied())
            .collect()
    }

    #[test]
    fn a_point_over_a_face_projects_into_it_and_a_far_one_onto_an_edge() {
        let mesh = shapes::grid(2, 2, 1.0);
        let q = positions(&mesh);
        let surface = EmbeddedSurface::new(&mesh, &q, 3);
        let topo = mesh.topology();
        for (f, corners) in mesh.faces().iter().enumerate() {
            let bary = [0.2, 0.3, 0.5];
            let mut p = [0.0; 3];
            for i in 0..3 {
                let c = mesh.positions()[corners[i] as usize];
                for j in 0..3 {
                    p[j] += bary[i] * c[j];
                }
            }
            // Lifted off the plane: the projection is the same point.
            p[2] += 0.7;
            let all: Vec<u32> = (0..mesh.n_faces() as u32).collect();
            let (d, point) = surface.closest(&p, &all).unwrap();
            assert!((d - 0.49).abs() < 1e-12, "{d}");
            let SurfacePoint::Face { face, bary: got } = point else {
                panic!("{point:?}");
            };
            // Interior point: found on its own face.
            assert_eq!(face.idx(), f);
            for i in 0..3 {
                assert!((got[i] - bary[i]).abs() < 1e-12, "{got:?}");
            }
        }
        // Beyond the grid's corner (0, 0): the corner itself.
        let p = [-1.0, -2.0, 0.0];
        let around = faces_around(&topo, 0, 2);
        let (d, point) = surface.closest(&p, &around).unwrap();
        assert!((d - 5.0).abs() < 1e-12, "{d}");
        assert!(point.position(&mesh).iter().all(|c| c.abs() < 1e-12));
    }

    #[test]
    fn a_vertex_of_the_embedding_maps_to_itself() {
        let mesh = shapes::icosphere(2, 1.0);
        let q = positions(&mesh);
        let surface = EmbeddedSurface::new(&mesh, &q, 3);
        let topo = mesh.topology();
        let map: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
        let points = precise_map(&surface, &topo, &q, &map, 1);
        for (v, p) in points.iter().enumerate() {
            let at = p.position(&mesh);
            let want = mesh.positions()[v];
            assert!(mesh_core::geometry::dist(at, want) < 1e-9, "{v}");
            let SurfacePoint::Face { bary, .. } = p else {
                panic!()
            };
            assert!(bary.iter().any(|&b| (b - 1.0).abs() < 1e-9), "{bary:?}");
        }
    }

    #[test]
    fn a_point_within_the_bases_agreement_of_a_vertex_is_that_vertex_exactly() {
        let mesh = shapes::icosphere(2, 1.0);
        let q = positions(&mesh);
        let surface = EmbeddedSurface::new(&mesh, &q, 3);
        let topo = mesh.topology();
        let around = faces_around(&topo, 0, 2);
        let (v, w) = (
            mesh.positions()[0],
            mesh.positions()[topo.vertex_neighbors.row(0)[0] as usize],
        );
        // Moved towards a neighbour by a fraction of the norm (1): below the
        // threshold the corner's weight is exactly 1, above it is not.
        for (step, exact) in [(1e-8, true), (1e-4, false)] {
            let p: Vec<f64> = (0..3)
                .map(|i| v[i] + step * (w[i] - v[i]) / mesh_core::geometry::dist(v, w))
                .collect();
            let (_, point) = surface.closest(&p, &around).unwrap();
            let SurfacePoint::Face { face, bary } = point else {
                panic!("{point:?}")
            };
            let corner = mesh.faces()[face.idx()]
                .iter()
                .position(|&c| c == 0)
                .unwrap();
            assert_eq!(bary[corner] == 1.0, exact, "{step}: {bary:?}");
            assert!(bary[corner] > 1.0 - 1e-3, "{step}: {bary:?}");
        }
    }
}
