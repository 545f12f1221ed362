//! Sources of distance fields: vertices or points on faces.

use mesh_core::{MeshError, Result, SurfacePoint, TriMesh, VertexId, geometry};

/// Where a distance field starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// A vertex.
    Vertex(u32),
    /// A point on the surface (a vertex or a point inside a face).
    Point(SurfacePoint),
}

impl From<u32> for Source {
    fn from(v: u32) -> Self {
        Source::Vertex(v)
    }
}

/// The sources as surface points, each checked against `mesh`; at least one.
pub(crate) fn validated(mesh: &TriMesh, sources: &[Source]) -> Result<Vec<SurfacePoint>> {
    if sources.is_empty() {
        return Err(MeshError::InvalidParameter {
            name: "sources",
            reason: "at least one source is needed".into(),
        });
    }
    sources
        .iter()
        .map(|s| {
            let p = match *s {
                Source::Vertex(v) => SurfacePoint::Vertex(VertexId(v)),
                Source::Point(p) => p,
            };
            p.validate(mesh)
                .map_err(|problem| MeshError::InvalidParameter {
                    name: "sources",
                    reason: problem.to_string(),
                })?;
            Ok(p)
        })
        .collect()
}

/// Initial `(vertex, distance)` values of a front started at `sources`: 0 at a
/// source vertex; for a point inside a face, the straight-line distance to each
/// corner (exact within the flat face).
pub(crate) fn seeds(mesh: &TriMesh, sources: &[Source]) -> Result<Vec<(u32, f64)>> {
    let mut out = Vec::with_capacity(3 * sources.len());
    for p in validated(mesh, sources)? {
        match p {
            SurfacePoint::Vertex(v) => out.push((v.0, 0.0)),
            SurfacePoint::Face { face, .. } => {
                let x = p.position(mesh);
                for v in mesh.face(face) {
                    out.push((v.0, geometry::dist(x, mesh.position(v))));
                }
            }
        }
    }
    Ok(out)
}

/// A validated source as vertex weights: `(v, 1)` for a vertex, the corners with
/// their barycentric coordinates for a face point.
pub(crate) fn vertex_weights(mesh: &TriMesh, p: &SurfacePoint) -> Vec<(u32, f64)> {
    match *p {
        SurfacePoint::Vertex(v) => vec![(v.0, 1.0)],
        SurfacePoint::Face { face, bary } => {
            let t = mesh.face(face);
            (0..3).map(|k| (t[k].0, bary[k])).collect()
        }
    }
}
