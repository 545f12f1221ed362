//! The triangle mesh type and its per-element geometry.

use crate::error::{MeshError, Result};
use crate::geometry::{self, Vec3};
use crate::ids::{FaceId, VertexId};

/// A triangle mesh: `f64` positions and `u32` triangles.
///
/// A `TriMesh` is always valid in the sense of [`TriMesh::new`]: every index is in
/// range, every coordinate finite and no triangle repeats a vertex. Zero-area
/// triangles are allowed (they occur in real data) and reported by
/// [`TriMesh::degenerate_faces`]; operators that cannot handle them say so.
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh {
    positions: Vec<Vec3>,
    faces: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Build a mesh, checking that it has at least one face, that every index is in
    /// range, every coordinate finite and that no face repeats a vertex.
    pub fn new(positions: Vec<Vec3>, faces: Vec<[u32; 3]>) -> Result<Self> {
        if positions.is_empty() {
            return Err(MeshError::Empty { what: "vertices" });
        }
        if faces.is_empty() {
            return Err(MeshError::Empty { what: "faces" });
        }
        if positions.len() > u32::MAX as usize {
            return Err(MeshError::TooManyVertices {
                vertices: positions.len(),
            });
        }
        if let Some(v) = positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(MeshError::NonFinite { vertex: v });
        }
        let n = positions.len();
        for (f, tri) in faces.iter().enumerate() {
            for &i in tri {
                if i as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        face: f,
                        index: i as u64,
                        vertices: n,
                    });
                }
            }
            if tri[0] == tri[1] || tri[0] == tri[2] {
                return Err(MeshError::RepeatedVertex {
                    face: f,
                    vertex: tri[0],
                });
            }
            if tri[1] == tri[2] {
                return Err(MeshError::RepeatedVertex {
                    face: f,
                    vertex: tri[1],
                });
            }
        }
        Ok(Self { positions, faces })
    }

    /// Number of vertices.
    #[inline]
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    #[inline]
    pub fn n_faces(&self) -> usize {
        self.faces.len()
    }

    /// All vertex positions.
    #[inline]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// All triangles, as vertex indices.
    #[inline]
    pub fn faces(&self) -> &[[u32; 3]] {
        &self.faces
    }

    /// Position of one vertex.
    #[inline]
    pub fn position(&self, v: VertexId) -> Vec3 {
        self.positions[v.idx()]
    }

    /// The three vertices of one face.
    #[inline]
    pub fn face(&self, f: FaceId) -> [VertexId; 3] {
        let t = self.faces[f.idx()];
        [VertexId(t[0]), VertexId(t[1]), VertexId(t[2])]
    }

    /// The three corner positions of one face.
    #[inline]
    pub fn face_corners(&self, f: usize) -> [Vec3; 3] {
        let t = self.faces[f];
        [
            self.positions[t[0] as usize],
            self.positions[t[1] as usize],
            self.positions[t[2] as usize],
        ]
    }

    /// The same triangulation with other positions (a pose, a noisy copy...).
    pub fn with_positions(&self, positions: Vec<Vec3>) -> Result<Self> {
        if positions.len() != self.positions.len() {
            return Err(MeshError::SizeMismatch {
                what: "positions",
                found: positions.len(),
                expected: self.positions.len(),
            });
        }
        if let Some(v) = positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(MeshError::NonFinite { vertex: v });
        }
        Ok(Self {
            positions,
            faces: self.faces.clone(),
        })
    }

    /// A copy whose vertices are renumbered: new vertex `i` is old vertex
    /// `order[i]`. `order` must be a permutation of `0..n`.
    pub fn permuted(&self, order: &[u32]) -> Result<Self> {
        let n = self.n_vertices();
        if order.len() != n {
            return Err(MeshError::SizeMismatch {
                what: "permutation entries",
                found: order.len(),
                expected: n,
            });
        }
        let mut inverse = vec![u32::MAX; n];
        for (new, &old) in order.iter().enumerate() {
            if old as usize >= n || inverse[old as usize] != u32::MAX {
                return Err(MeshError::InvalidParameter {
                    name: "order",
                    reason: "not a permutation".into(),
                });
            }
            inverse[old as usize] = new as u32;
        }
        let positions = order.iter().map(|&o| self.positions[o as usize]).collect();
        let faces = self
            .faces
            .iter()
            .map(|t| t.map(|v| inverse[v as usize]))
            .collect();
        Ok(Self { positions, faces })
    }

    /// Area of every face.
    pub fn face_areas(&self) -> Vec<f64> {
        (0..self.n_faces())
            .map(|f| {
                let [a, b, c] = self.face_corners(f);
                geometry::triangle_area(a, b, c)
            })
            .collect()
    }

    /// Unit normal of every face (right-hand rule); zero for a degenerate face.
    pub fn face_normals(&self) -> Vec<Vec3> {
        (0..self.n_faces())
            .map(|f| {
                let [a, b, c] = self.face_corners(f);
                unit_or_zero(geometry::cross(geometry::sub(b, a), geometry::sub(c, a)))
            })
            .collect()
    }

    /// Area-weighted unit vertex normals; zero where all incident faces are degenerate.
    pub fn vertex_normals(&self) -> Vec<Vec3> {
        let mut acc = vec![[0.0; 3]; self.n_vertices()];
        for (f, t) in self.faces.iter().enumerate() {
            let [a, b, c] = self.face_corners(f);
            // Twice the area times the unit normal.
            let n = geometry::cross(geometry::sub(b, a), geometry::sub(c, a));
            for &v in t {
                acc[v as usize] = geometry::add(acc[v as usize], n);
            }
        }
        acc.into_iter().map(unit_or_zero).collect()
    }

    /// The smallest interior angle of each face, in degrees (0 for a
    /// degenerate face).
    pub fn min_angles(&self) -> Vec<f64> {
        (0..self.n_faces())
            .map(|f| {
                let c = self.face_corners(f);
                (0..3)
                    .map(|k| {
                        let a = geometry::sub(c[(k + 1) % 3], c[k]);
                        let b = geometry::sub(c[(k + 2) % 3], c[k]);
                        let d = geometry::norm(a) * geometry::norm(b);
                        if d > 0.0 {
                            (geometry::dot(a, b) / d)
                                .clamp(-1.0, 1.0)
                                .acos()
                                .to_degrees()
                        } else {
                            0.0
                        }
                    })
                    .fold(180.0, f64::min)
            })
            .collect()
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        self.face_areas().iter().sum()
    }

    /// Lumped (barycentric) vertex mass: a third of the area of each incident face.
    /// The masses sum to [`TriMesh::area`].
    pub fn vertex_mass(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.n_vertices()];
        for (f, t) in self.faces.iter().enumerate() {
            let [a, b, c] = self.face_corners(f);
            let third = geometry::triangle_area(a, b, c) / 3.0;
            for &v in t {
                m[v as usize] += third;
            }
        }
        m
    }

    /// Each vertex's share of the surface area: [`TriMesh::vertex_mass`]
    /// divided by its sum (all zero on a mesh of zero area).
    pub fn vertex_area_shares(&self) -> Vec<f64> {
        let mass = self.vertex_mass();
        let total = mass.iter().sum::<f64>().max(f64::MIN_POSITIVE);
        mass.iter().map(|m| m / total).collect()
    }

    /// Faces whose area is below `1e-12` times the squared mean edge length
    /// (numerically zero at any scale).
    pub fn degenerate_faces(&self) -> Vec<FaceId> {
        let h = self.mean_edge_length();
        let tol = 1e-12 * h * h;
        self.face_areas()
            .iter()
            .enumerate()
            .filter(|(_, a)| **a <= tol)
            .map(|(f, _)| FaceId(f as u32))
            .collect()
    }

    /// Axis-aligned bounding box `(min, max)`.
    pub fn bounding_box(&self) -> (Vec3, Vec3) {
        crate::geometry::bounding_box(&self.positions)
    }
}

/// `n / |n|`, or zero for the zero vector.
fn unit_or_zero(n: Vec3) -> Vec3 {
    let l = geometry::norm(n);
    if l > 0.0 {
        geometry::scale(n, 1.0 / l)
    } else {
        [0.0; 3]
    }
}

/// Mean length of the given edges.
pub fn mean_edge_length(positions: &[Vec3], edges: &[[u32; 2]]) -> f64 {
    if edges.is_empty() {
        return 0.0;
    }
    let total: f64 = edges
        .iter()
        .map(|e| geometry::dist(positions[e[0] as usize], positions[e[1] as usize]))
        .sum();
    total / edges.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> TriMesh {
        TriMesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn validation_rejects_bad_input() {
        let p = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert!(matches!(
            TriMesh::new(p.clone(), vec![[0, 1, 3]]),
            Err(MeshError::IndexOutOfRange {
                face: 0,
                index: 3,
                vertices: 3
            })
        ));
        assert!(matches!(
            TriMesh::new(p.clone(), vec![[0, 1, 1]]),
            Err(MeshError::RepeatedVertex { face: 0, vertex: 1 })
        ));
        let mut q = p.clone();
        q[2][1] = f64::NAN;
        assert!(matches!(
            TriMesh::new(q, vec![[0, 1, 2]]),
            Err(MeshError::NonFinite { vertex: 2 })
        ));
        assert!(matches!(
            TriMesh::new(p, vec![]),
            Err(MeshError::Empty { what: "faces" })
        ));
        assert!(matches!(
            TriMesh::new(vec![], vec![]),
            Err(MeshError::Empty { what: "vertices" })
        ));
    }

    #[test]
    fn square_geometry() {
        let m = square();
        assert!((m.area() - 1.0).abs() < 1e-15);
        let mass = m.vertex_mass();
        assert!((mass.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((mass[0] - 1.0 / 3.0).abs() < 1e-15);
        assert!((mass[1] - 1.0 / 6.0).abs() < 1e-15);
        // The same square scaled by 3: area 9, the same shares.
        let big = TriMesh::new(
            m.positions().iter().map(|p| p.map(|c| 3.0 * c)).collect(),
            m.faces().to_vec(),
        )
        .unwrap();
        let shares = big.vertex_area_shares();
        assert!((shares[0] - 1.0 / 3.0).abs() < 1e-15 && (shares[1] - 1.0 / 6.0).abs() < 1e-15);
        assert!((shares.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        let n = m.face_normals();
        assert_eq!(n[0], [0.0, 0.0, 1.0]);
        let mel = m.mean_edge_length();
        assert!((mel - (4.0 + 2f64.sqrt()) / 5.0).abs() < 1e-15);
        assert!(m.degenerate_faces().is_empty());
    }

    #[test]
    fn degenerate_face_is_reported_not_rejected() {
        let m = TriMesh::new(
            vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2], [0, 1, 3]],
        )
        .unwrap();
        assert_eq!(m.degenerate_faces(), vec![FaceId(0)]);
    }

    #[test]
    fn permutation_preserves_geometry() {
        let m = square();
        let p = m.permuted(&[2, 0, 3, 1]).unwrap();
        assert_eq!(p.position(VertexId(0)), m.position(VertexId(2)));
        assert!((p.area() - m.area()).abs() < 1e-15);
        assert!(m.permuted(&[0, 0, 1, 2]).is_err());
    }
}
