//! Reading distance fields: at a surface point, and among samples.

use crate::Engine;
use mesh_core::{MeshError, Result, SurfacePoint, TriMesh};

/// A distance field read at a surface point: the value at a vertex, or the
/// barycentric interpolation of the corner values on a face.
pub fn interpolate(mesh: &TriMesh, row: &[f64], p: &SurfacePoint) -> f64 {
    match *p {
        SurfacePoint::Vertex(v) => row[v.idx()],
        SurfacePoint::Face { face, bary } => {
            let t = mesh.face(face);
            (0..3).map(|k| bary[k] * row[t[k].idx()]).sum()
        }
    }
}

/// The symmetric matrix of distances among `samples` (row-major, `k x k`),
/// symmetrized as `(d_ij + d_ji) / 2`.
pub fn sample_distances(engine: &Engine, samples: &[u32]) -> Result<Vec<f64>> {
    let k = samples.len();
    if let Some(&bad) = samples.iter().find(|&&s| s as usize >= engine.n_vertices()) {
        return Err(MeshError::InvalidParameter {
            name: "samples",
            reason: format!(
                "vertex {bad} out of range ({} vertices)",
                engine.n_vertices()
            ),
        });
    }
    let d = std::sync::Mutex::new(vec![0.0; k * k]);
    engine.rows(samples, |i, row| {
        let mut d = d.lock().unwrap_or_else(|p| p.into_inner());
        for (j, &s) in samples.iter().enumerate() {
            d[i * k + j] = row[s as usize];
        }
    })?;
    let mut d = d.into_inner().unwrap_or_else(|p| p.into_inner());
    for i in 0..k {
        d[i * k + i] = 0.0;
        for j in 0..i {
            let m = 0.5 * (d[i * k + j] + d[j * k + i]);
            d[i * k + j] = m;
            d[j * k + i] = m;
        }
    }
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Engine, Method};
    use mesh_core::shapes;

    #[test]
    fn sample_matrix_is_symmetric_and_matches_rows() {
        let m = shapes::icosphere(3, 1.0);
        let t = m.topology();
        let e = Engine::new(Method::Fmm, &m, &t).unwrap();
        let s = mesh_core::sampling::farthest_point_sampling(&e, 12, 0).unwrap();
        let d = sample_distances(&e, &s.samples).unwrap();
        let k = s.samples.len();
        for i in 0..k {
            assert_eq!(d[i * k + i], 0.0);
            for j in 0..k {
                assert_eq!(d[i * k + j], d[j * k + i]);
                // Great-circle distances on the unit sphere are at most pi.
                assert!(d[i * k + j] <= std::f64::consts::PI * 1.01);
                for l in 0..k {
                    // Triangle inequality, up to discretization error.
                    assert!(d[i * k + j] <= d[i * k + l] + d[l * k + j] + 0.02);
                }
            }
        }
        // The first two samples of a sphere are antipodal: about pi apart (a
        // little less on the inscribed polyhedron).
        assert!(
            d[1] < std::f64::consts::PI && d[1] > 0.97 * std::f64::consts::PI,
            "{}",
            d[1]
        );
    }
}
