//! What a method returns: points on a surface, dense or sparse
//! correspondences between `Y` and `X`, and their checks.

use super::MatchError;
use crate::geometry::Vec3;
use crate::ids::{FaceId, VertexId};
use crate::mesh::TriMesh;

/// A point on a surface: a vertex, or a point inside a face given by barycentric
/// coordinates (non-negative, summing to 1, in the order of the face's corners).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SurfacePoint {
    /// A vertex.
    Vertex(VertexId),
    /// A point on a face.
    Face {
        /// The face.
        face: FaceId,
        /// Barycentric coordinates.
        bary: [f64; 3],
    },
}

/// Why a correspondence as a whole is unusable.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum OutputDefect {
    /// It has no pairs.
    #[error("no pairs")]
    NoPairs,
    /// A dense correspondence without one pair per vertex of Y.
    #[error("dense correspondence has {pairs} pairs for {vertices} vertices")]
    DenseCount {
        /// Its pairs.
        pairs: usize,
        /// Y's vertices.
        vertices: usize,
    },
    /// A dense pair out of Y's vertex order.
    #[error("dense pair {pair} does not start at vertex {pair} of Y")]
    DenseOrder {
        /// The pair (and the vertex it should start at).
        pair: usize,
    },
    /// Two pairs of a sparse correspondence start at one point of Y (the
    /// same vertex, or face points read at the same vertex): a sparse map
    /// is a set of points of Y, each at most once.
    #[error(
        "pairs {first} and {again} both start at vertex {vertex} of Y (each point of Y at most once)"
    )]
    RepeatedPoint {
        /// The earlier pair (0-based).
        first: usize,
        /// The later pair.
        again: usize,
        /// The vertex of Y they are read at.
        vertex: VertexId,
    },
}

/// Why a [`SurfacePoint`] is not a point of a mesh.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PointProblem {
    /// The vertex is not one of the mesh's.
    #[error("vertex {vertex} out of range ({vertices} vertices)")]
    VertexOutOfRange {
        /// The vertex.
        vertex: VertexId,
        /// The mesh's vertex count.
        vertices: usize,
    },
    /// The face is not one of the mesh's.
    #[error("face {face} out of range ({faces} faces)")]
    FaceOutOfRange {
        /// The face.
        face: FaceId,
        /// The mesh's face count.
        faces: usize,
    },
    /// The coordinates are not a point of the face.
    #[error("invalid barycentric coordinates {bary:?} on face {face}")]
    Barycentric {
        /// The face.
        face: FaceId,
        /// The coordinates.
        bary: [f64; 3],
    },
}

impl SurfacePoint {
    /// Check that the point exists on `mesh` (ids in range, barycentric
    /// coordinates finite, non-negative up to 1e-9 and summing to 1 within 1e-6).
    pub fn validate(&self, mesh: &TriMesh) -> Result<(), PointProblem> {
        match *self {
            SurfacePoint::Vertex(v) if v.idx() < mesh.n_vertices() => Ok(()),
            SurfacePoint::Vertex(vertex) => Err(PointProblem::VertexOutOfRange {
                vertex,
                vertices: mesh.n_vertices(),
            }),
            SurfacePoint::Face { face, bary } => {
                if face.idx() >= mesh.n_faces() {
                    return Err(PointProblem::FaceOutOfRange {
                        face,
                        faces: mesh.n_faces(),
                    });
                }
                let s: f64 = bary.iter().sum();
                if bary.iter().any(|b| !b.is_finite() || *b < -1e-9) || (s - 1.0).abs() > 1e-6 {
                    return Err(PointProblem::Barycentric { face, bary });
                }
                Ok(())
            }
        }
    }

    /// Position in space.
    pub fn position(&self, mesh: &TriMesh) -> Vec3 {
        match *self {
            SurfacePoint::Vertex(v) => mesh.position(v),
            SurfacePoint::Face { face, bary } => {
                let c = mesh.face_corners(face.idx());
                let mut p = [0.0; 3];
                for k in 0..3 {
                    for d in 0..3 {
                        p[d] += bary[k] * c[k][d];
                    }
                }
                p
            }
        }
    }

    /// The vertex itself, or the corner of the face with the largest weight.
    pub fn nearest_vertex(&self, mesh: &TriMesh) -> VertexId {
        match *self {
            SurfacePoint::Vertex(v) => v,
            SurfacePoint::Face { face, bary } => {
                let k = (0..3)
                    .max_by(|&a, &b| bary[a].total_cmp(&bary[b]))
                    .unwrap_or(0);
                mesh.face(face)[k]
            }
        }
    }
}

/// Whether a method returns a match for every vertex of `Y` or for a few points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Density {
    /// One pair per vertex of `Y`, in vertex order.
    Dense,
    /// A few pairs (LB: about 10, GMDS: about 50).
    Sparse,
}

/// A correspondence between a transformed shape `Y` and its null `X`: pairs
/// `(y_k, x_k)`, plus diagnostics (name, value) the method wants reported.
#[derive(Clone, Debug, PartialEq)]
pub struct Correspondence {
    /// `(point on Y, point on X)`.
    pub pairs: Vec<(SurfacePoint, SurfacePoint)>,
    /// Dense or sparse.
    pub density: Density,
    /// Method diagnostics, such as iterations or final energy.
    pub diagnostics: Vec<(String, f64)>,
    /// Seconds the method reports for itself (an external program: its
    /// process's wall time), recorded instead of the caller's clock.
    pub reported_seconds: Option<f64>,
}

impl Correspondence {
    /// A dense vertex-to-vertex map: `map[y]` is the vertex of `X` matched to
    /// vertex `y` of `Y`.
    pub fn dense(map: &[u32]) -> Self {
        Self {
            pairs: map
                .iter()
                .enumerate()
                .map(|(y, &x)| {
                    (
                        SurfacePoint::Vertex(VertexId(y as u32)),
                        SurfacePoint::Vertex(VertexId(x)),
                    )
                })
                .collect(),
            density: Density::Dense,
            diagnostics: Vec::new(),
            reported_seconds: None,
        }
    }

    /// A sparse set of pairs.
    pub fn sparse(pairs: Vec<(SurfacePoint, SurfacePoint)>) -> Self {
        Self {
            pairs,
            density: Density::Sparse,
            diagnostics: Vec::new(),
            reported_seconds: None,
        }
    }

    /// Add a diagnostic value.
    pub fn with_diagnostic(mut self, name: &str, value: f64) -> Self {
        self.diagnostics.push((name.to_string(), value));
        self
    }

    /// Check every point against its mesh, and that a dense correspondence has one
    /// pair per vertex of `Y`, in order.
    pub fn validate(&self, y: &TriMesh, x: &TriMesh) -> Result<(), MatchError> {
        if self.pairs.is_empty() {
            return Err(MatchError::InvalidOutput {
                defect: OutputDefect::NoPairs,
            });
        }
        if self.density == Density::Dense {
            if self.pairs.len() != y.n_vertices() {
                return Err(MatchError::InvalidOutput {
                    defect: OutputDefect::DenseCount {
                        pairs: self.pairs.len(),
                        vertices: y.n_vertices(),
                    },
                });
            }
            for (i, (p, _)) in self.pairs.iter().enumerate() {
                if *p != SurfacePoint::Vertex(VertexId(i as u32)) {
                    return Err(MatchError::InvalidOutput {
                        defect: OutputDefect::DenseOrder { pair: i },
                    });
                }
            }
        }
        for (pair, (p, q)) in self.pairs.iter().enumerate() {
            p.validate(y).map_err(|problem| MatchError::InvalidPoint {
                pair,
                on: "Y",
                problem,
            })?;
            q.validate(x).map_err(|problem| MatchError::InvalidPoint {
                pair,
                on: "X",
                problem,
            })?;
        }
        if let Some((first, again, vertex)) = self
            .repeated_point(y)
            .filter(|_| self.density == Density::Sparse)
        {
            return Err(MatchError::InvalidOutput {
                defect: OutputDefect::RepeatedPoint {
                    first,
                    again,
                    vertex,
                },
            });
        }
        Ok(())
    }

    /// The first two pairs whose points of `Y` are read at one vertex (the
    /// measure reads a point's ground truth at its nearest vertex), if any.
    /// The points must be points of `y` ([`SurfacePoint::validate`]).
    pub fn repeated_point(&self, y: &TriMesh) -> Option<(usize, usize, VertexId)> {
        let mut first_at: std::collections::HashMap<u32, usize> =
            std::collections::HashMap::with_capacity(self.pairs.len());
        for (k, (p, _)) in self.pairs.iter().enumerate() {
            let v = p.nearest_vertex(y);
            if let Some(&first) = first_at.get(&v.0) {
                return Some((first, k, v));
            }
            first_at.insert(v.0, k);
        }
        None
    }

    /// The vertex of `X` matched to each vertex of `Y` for a dense map (face points
    /// rounded to their nearest corner); `None` for a sparse correspondence.
    pub fn vertex_map(&self, x: &TriMesh) -> Option<Vec<u32>> {
        (self.density == Density::Dense).then(|| {
            self.pairs
                .iter()
                .map(|(_, q)| q.nearest_vertex(x).0)
                .collect()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn correspondence_validation() {
        let m = shapes::tetrahedron();
        let c = Correspondence::dense(&[0, 1, 2, 3]);
        assert!(c.validate(&m, &m).is_ok());
        assert_eq!(c.vertex_map(&m), Some(vec![0, 1, 2, 3]));
        assert!(matches!(
            Correspondence::dense(&[0, 1, 2]).validate(&m, &m),
            Err(MatchError::InvalidOutput {
                defect: OutputDefect::DenseCount {
                    pairs: 3,
                    vertices: 4
                }
            })
        ));
        assert!(matches!(
            Correspondence::dense(&[0, 1, 2, 9]).validate(&m, &m),
            Err(MatchError::InvalidPoint {
                pair: 3,
                on: "X",
                ..
            })
        ));
        assert!(matches!(
            Correspondence::sparse(Vec::new()).validate(&m, &m),
            Err(MatchError::InvalidOutput {
                defect: OutputDefect::NoPairs
            })
        ));
        let mut swapped = Correspondence::dense(&[0, 1, 2, 3]);
        swapped.pairs.swap(1, 2);
        assert!(matches!(
            swapped.validate(&m, &m),
            Err(MatchError::InvalidOutput {
                defect: OutputDefect::DenseOrder { pair: 1 }
            })
        ));
        let face = SurfacePoint::Face {
            face: FaceId(0),
            bary: [0.2, 0.7, 0.1],
        };
        let s = Correspondence::sparse(vec![(SurfacePoint::Vertex(VertexId(0)), face)]);
        assert!(s.validate(&m, &m).is_ok());
        assert_eq!(face.nearest_vertex(&m), m.face(FaceId(0))[1]);
        let bad = SurfacePoint::Face {
            face: FaceId(0),
            bary: [0.5, 0.7, f64::NAN],
        };
        assert!(
            Correspondence::sparse(vec![(bad, bad)])
                .validate(&m, &m)
                .is_err()
        );
    }
}

#[cfg(test)]
mod repeated_tests {
    use super::*;
    use crate::shapes::icosphere;

    #[test]
    fn a_sparse_correspondence_holds_each_point_of_y_once() {
        let y = icosphere(1, 1.0);
        let v = |i: u32| SurfacePoint::Vertex(VertexId(i));
        let ok = Correspondence::sparse(vec![(v(0), v(1)), (v(1), v(2))]);
        assert!(ok.validate(&y, &y).is_ok());
        // Vertex 0 twice, the second time as a face point read at it.
        let face = y
            .faces()
            .iter()
            .position(|f| f[0] == 0)
            .expect("a face at vertex 0");
        let at_0 = SurfacePoint::Face {
            face: FaceId(face as u32),
            bary: [0.8, 0.1, 0.1],
        };
        let twice = Correspondence::sparse(vec![(v(0), v(1)), (v(5), v(2)), (at_0, v(3))]);
        assert!(matches!(
            twice.validate(&y, &y),
            Err(MatchError::InvalidOutput {
                defect: OutputDefect::RepeatedPoint {
                    first: 0,
                    again: 2,
                    vertex: VertexId(0)
                }
            })
        ));
    }
}
