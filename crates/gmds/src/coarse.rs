//! The coarse target: a decimated copy of X with every geodesic distance
//! between its vertices, and distances between points on its faces
//! interpolated from them.
//!
//! The decimation is the one the dataset's sampling class uses
//! ([`mesh_core::remesh::decimate`]): shortest edge first, then tangential
//! relaxation on X. It is not a quadric-error decimation on purpose: the
//! points move over the coarse faces and the interpolation error grows with
//! a face's size, so even triangles serve better than triangles that follow
//! curvature and leave flat parts coarse.

use geodesics::{Engine, Method};
use mesh_core::remesh::decimate::decimate_within;
use mesh_core::sampling::{DistanceField, TIE_MARGIN, farthest_point_sampling_within};
use mesh_core::{CacheKey, FaceId, MatchError, Topology, TriMesh};

/// A point on a face of the coarse mesh: the face and barycentric weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// The face.
    pub face: u32,
    /// Barycentric weights of its corners (non-negative, summing to 1).
    pub bary: [f64; 3],
}

/// A decimated X with its vertex-to-vertex geodesic distances.
#[derive(Debug)]
pub struct Coarse {
    /// The coarse mesh.
    pub mesh: TriMesh,
    /// Its topology.
    pub topo: Topology,
    /// `m x m` geodesic distances (fast marching on the coarse mesh,
    /// symmetrized).
    distances: Vec<f64>,
    /// Farthest-point order of the first vertices (the initialization's
    /// candidates).
    pub samples: Vec<u32>,
}

/// Rows of the distance matrix as a distance field (for sampling).
struct Rows<'a> {
    d: &'a [f64],
    m: usize,
}

impl DistanceField for Rows<'_> {
    fn n_vertices(&self) -> usize {
        self.m
    }

    fn distances_from(&self, source: u32, out: &mut [f64]) -> mesh_core::Result<()> {
        let s = source as usize;
        out.copy_from_slice(&self.d[s * self.m..(s + 1) * self.m]);
        Ok(())
    }
}

/// The parameters a [`Coarse`] depends on: its key in the shape's cache.
#[derive(Clone, Debug, Hash, PartialEq, Eq)]
pub struct CoarseKey {
    /// About how many vertices the coarse mesh has.
    pub vertices: usize,
    /// Farthest-point samples kept as initialization candidates.
    pub samples: usize,
}

impl CacheKey for CoarseKey {
    type Value = Coarse;
}

impl Coarse {
    /// Decimate `mesh` to about `m` vertices (a mesh with fewer is used as it
    /// is), compute all distances and `samples` farthest-point samples.
    pub fn new(
        mesh: &TriMesh,
        topo: &Topology,
        m: usize,
        samples: usize,
    ) -> Result<Self, MatchError> {
        let coarse = if mesh.n_vertices() > m {
            decimate_within(mesh, topo, m, 2, &mut || 0.0, TIE_MARGIN)?.mesh
        } else {
            mesh.clone()
        };
        let ctopo = coarse.topology();
        if ctopo.n_components() != 1 {
            return Err(MatchError::Components {
                what: "the coarse mesh",
                found: ctopo.n_components(),
            });
        }
        let n = coarse.n_vertices();
        let engine = Engine::new(Method::Fmm, &coarse, &ctopo)?;
        let all: Vec<u32> = (0..n as u32).collect();
        // Every vertex a sample: the whole matrix, symmetrized.
        let d = geodesics::sample_distances(&engine, &all)?;
        if let Some(bad) = d.iter().position(|x| !x.is_finite()) {
            return Err(MatchError::NotConnected {
                what: "coarse vertices",
                a: (bad / n) as u32,
                b: (bad % n) as u32,
            });
        }
        let count = samples.min(n);
        let samples =
            farthest_point_sampling_within(&Rows { d: &d, m: n }, count, 0, TIE_MARGIN)?.samples;
        Ok(Self {
            mesh: coarse,
            topo: ctopo,
            distances: d,
            samples,
        })
    }

    /// Number of coarse vertices.
    pub fn m(&self) -> usize {
        self.mesh.n_vertices()
    }

    /// Distance between coarse vertices `a` and `b`.
    #[inline]
    pub fn d(&self, a: u32, b: u32) -> f64 {
        self.distances[a as usize * self.m() + b as usize]
    }

    /// The corners of face `f`.
    #[inline]
    pub fn corners(&self, f: u32) -> [u32; 3] {
        self.mesh.faces()[f as usize]
    }

    /// Distances from each corner of face `f` to point `q`:
    /// `a[c] = sum_b q.bary[b] d(t_c, s_b)`, so that the distance from the point
    /// of `f` with weights `u` to `q` is `u . a`.
    #[inline]
    pub fn corner_distances(&self, f: u32, q: &Point) -> [f64; 3] {
        let t = self.corners(f);
        let s = self.corners(q.face);
        let mut a = [0.0; 3];
        for c in 0..3 {
            for b in 0..3 {
                a[c] += q.bary[b] * self.d(t[c], s[b]);
            }
        }
        a
    }

    /// The interpolated distance between two points,
    /// `d(p, q) = sum_{a,b} p_a q_b d(t_a, s_b)` (bilinear in the weights;
    /// exact at vertices, continuous across edges).
    pub fn distance(&self, p: &Point, q: &Point) -> f64 {
        let a = self.corner_distances(p.face, q);
        (0..3).map(|c| p.bary[c] * a[c]).sum()
    }

    /// Distances from every coarse vertex to point `q`.
    pub fn vertex_distances(&self, q: &Point, out: &mut [f64]) {
        let s = self.corners(q.face);
        let m = self.m();
        for (v, o) in out.iter_mut().enumerate().take(m) {
            *o = (0..3)
                .map(|b| q.bary[b] * self.distances[v * m + s[b] as usize])
                .sum();
        }
    }

    /// A point at vertex `v` (on one of its faces).
    pub fn at_vertex(&self, v: u32) -> Point {
        let f = self.topo.vertex_faces.row(v as usize)[0];
        let t = self.corners(f);
        let mut bary = [0.0; 3];
        for c in 0..3 {
            if t[c] == v {
                bary[c] = 1.0;
            }
        }
        Point { face: f, bary }
    }

    /// The face across the edge opposite corner `c` of face `f`.
    pub fn across(&self, f: u32, c: usize) -> Option<u32> {
        self.topo.face_neighbor(FaceId(f), (c + 1) % 3).map(|g| g.0)
    }

    /// Position of a point in space.
    pub fn position(&self, p: &Point) -> [f64; 3] {
        let t = self.corners(p.face);
        let pos = self.mesh.positions();
        let mut x = [0.0; 3];
        for c in 0..3 {
            for k in 0..3 {
                x[k] += p.bary[c] * pos[t[c] as usize][k];
            }
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geodesics::Source;
    use mesh_core::shapes;

    #[test]
    fn interpolated_distances_agree_with_fields_from_the_points() {
        // On a fine sphere of radius 1, decimated to 600 vertices: the
        // interpolated distance between face points against fast marching
        // from one of them on the coarse mesh, and against the great circle.
        let fine = shapes::icosphere(4, 1.0);
        let c = Coarse::new(&fine, &fine.topology(), 600, 10).unwrap();
        assert!((580..=620).contains(&c.m()), "{}", c.m());
        let engine = Engine::new(Method::Fmm, &c.mesh, &c.topo).unwrap();
        let mut row = vec![0.0; c.m()];
        let (mut worst_fmm, mut worst_exact) = (0.0f64, 0.0f64);
        for (fp, fq) in [(0u32, 300u32), (17, 900), (411, 5), (1000, 1001)] {
            let p = Point {
                face: fp % c.mesh.n_faces() as u32,
                bary: [0.2, 0.5, 0.3],
            };
            let q = Point {
                face: fq % c.mesh.n_faces() as u32,
                bary: [0.6, 0.1, 0.3],
            };
            let d = c.distance(&p, &q);
            assert!((d - c.distance(&q, &p)).abs() < 1e-12);
            engine
                .distances(
                    &[Source::Point(mesh_core::SurfacePoint::Face {
                        face: FaceId(p.face),
                        bary: p.bary,
                    })],
                    &mut row,
                )
                .unwrap();
            let t = c.corners(q.face);
            let direct: f64 = (0..3).map(|b| q.bary[b] * row[t[b] as usize]).sum();
            let (x, y) = (c.position(&p), c.position(&q));
            let cos = (x[0] * y[0] + x[1] * y[1] + x[2] * y[2])
                / (mesh_core::geometry::norm(x) * mesh_core::geometry::norm(y));
            let exact = cos.clamp(-1.0, 1.0).acos();
            if exact > 0.3 {
                worst_fmm = worst_fmm.max((d - direct).abs() / direct);
                worst_exact = worst_exact.max((d - exact).abs() / exact);
            }
        }
        assert!(worst_fmm < 0.03, "against fast marching: {worst_fmm}");
        assert!(
            worst_exact < 0.04,
            "against the great circle: {worst_exact}"
        );
        // At vertices the interpolation is the matrix itself.
        let (a, b) = (c.at_vertex(3), c.at_vertex(200));
        assert!((c.distance(&a, &b) - c.d(3, 200)).abs() < 1e-12);
    }
}
