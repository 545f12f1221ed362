//! Closest points on a surface: for the vertices of a new triangulation of
//! it, and to carry a point of one mesh onto another of the same surface.

use crate::geometry::{self, Vec3};
use crate::ids::FaceId;
use crate::knn::NearestNeighbors;
use crate::matcher::SurfacePoint;
use crate::{Topology, TriMesh};

/// The point of triangle `abc` closest to `q`: the projection onto the plane
/// when it falls inside, else the closest point of the nearest edge.
pub fn closest_on_triangle(q: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let ab = geometry::sub(b, a);
    let ac = geometry::sub(c, a);
    let n = geometry::cross(ab, ac);
    let nn = geometry::dot(n, n);
    if nn > 0.0 {
        let aq = geometry::sub(q, a);
        // Barycentric coordinates of the projection (Cramer on the plane).
        let v = geometry::dot(geometry::cross(aq, ac), n) / nn;
        let w = geometry::dot(geometry::cross(ab, aq), n) / nn;
        if v >= 0.0 && w >= 0.0 && v + w <= 1.0 {
            return geometry::add(
                a,
                geometry::add(geometry::scale(ab, v), geometry::scale(ac, w)),
            );
        }
    }
    let mut best = closest_on_segment(q, a, b);
    for p in [closest_on_segment(q, b, c), closest_on_segment(q, c, a)] {
        if geometry::dist2(q, p) < geometry::dist2(q, best) {
            best = p;
        }
    }
    best
}

fn closest_on_segment(q: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let ab = geometry::sub(b, a);
    let l = geometry::dot(ab, ab);
    if l <= 0.0 {
        return a;
    }
    let t = (geometry::dot(geometry::sub(q, a), ab) / l).clamp(0.0, 1.0);
    geometry::add(a, geometry::scale(ab, t))
}

/// Projection onto a mesh: the closest point among the faces around the few
/// vertices nearest to the query, which is exact for queries within about an
/// edge length of the surface (the only ones made here).
#[derive(Debug)]
pub struct Projector<'a> {
    mesh: &'a TriMesh,
    topo: &'a Topology,
    tree: NearestNeighbors,
}

impl<'a> Projector<'a> {
    /// Index `mesh`.
    pub fn new(mesh: &'a TriMesh, topo: &'a Topology) -> Self {
        Self {
            mesh,
            topo,
            tree: NearestNeighbors::from_points3(mesh.positions()),
        }
    }

    /// The nearest vertex of the mesh to `q`.
    pub fn nearest_vertex(&self, q: Vec3) -> u32 {
        self.tree.nearest(&q).map_or(0, |(v, _)| v)
    }

    /// The closest point of the surface to `q`.
    pub fn project(&self, q: Vec3) -> Vec3 {
        self.closest(q).1
    }

    /// The face holding the closest point, and the point.
    fn closest(&self, q: Vec3) -> (usize, Vec3) {
        let mut best = (0, q);
        let mut best_d = f64::INFINITY;
        for (v, _) in self.tree.knn(&q, 6) {
            for &f in self.topo.vertex_faces.row(v as usize) {
                let [a, b, c] = self.mesh.face_corners(f as usize);
                let p = closest_on_triangle(q, a, b, c);
                let d = geometry::dist2(p, q);
                if d < best_d {
                    best_d = d;
                    best = (f as usize, p);
                }
            }
        }
        best
    }

    /// The closest point of the surface to `q` as a point on a face.
    pub fn locate(&self, q: Vec3) -> SurfacePoint {
        let (f, p) = self.closest(q);
        let [a, b, c] = self.mesh.face_corners(f);
        SurfacePoint::Face {
            face: FaceId(f as u32),
            bary: barycentric(p, a, b, c),
        }
    }
}

/// Barycentric coordinates of `p` in triangle `abc` (of its projection onto
/// the plane), clamped to the triangle and summing to 1; the first corner for
/// a degenerate triangle.
pub fn barycentric(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> [f64; 3] {
    let ab = geometry::sub(b, a);
    let ac = geometry::sub(c, a);
    let n = geometry::cross(ab, ac);
    let nn = geometry::dot(n, n);
    if nn <= 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let ap = geometry::sub(p, a);
    let v = (geometry::dot(geometry::cross(ap, ac), n) / nn).max(0.0);
    let w = (geometry::dot(geometry::cross(ab, ap), n) / nn).max(0.0);
    let u = (1.0 - v - w).max(0.0);
    let s = u + v + w;
    [u / s, v / s, w / s]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_points_in_each_region_of_a_triangle() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert_eq!(
            closest_on_triangle([0.2, 0.3, 5.0], a, b, c),
            [0.2, 0.3, 0.0]
        );
        assert_eq!(closest_on_triangle([-1.0, -1.0, 1.0], a, b, c), a);
        assert_eq!(
            closest_on_triangle([0.5, -2.0, 0.0], a, b, c),
            [0.5, 0.0, 0.0]
        );
        let p = closest_on_triangle([1.0, 1.0, 0.0], a, b, c);
        assert!((p[0] - 0.5).abs() < 1e-12 && (p[1] - 0.5).abs() < 1e-12);
        let w = barycentric([0.2, 0.3, 0.0], a, b, c);
        assert!((w[0] - 0.5).abs() < 1e-12 && (w[1] - 0.2).abs() < 1e-12);
        assert!((w[2] - 0.3).abs() < 1e-12);
    }

    #[test]
    fn located_points_lie_on_the_surface_they_came_from() {
        let m = crate::shapes::icosphere(3, 1.0);
        let t = m.topology();
        let pr = Projector::new(&m, &t);
        for q in [[0.3, 0.5, 0.8], [1.2, -0.1, 0.05], [-0.4, -0.4, -0.9]] {
            let sp = pr.locate(q);
            sp.validate(&m).unwrap();
            let on = sp.position(&m);
            // The point lies on the polyhedron, near the sphere radius 1 ray.
            let r = geometry::norm(on);
            assert!((r - 1.0).abs() < 0.02, "{r}");
            assert!(geometry::dist(on, pr.project(q)) < 1e-12);
        }
    }
}
