//! Shot noise in the basis: a vertex pushed far off the surface (a spike)
//! is joined to its ring by long, thin triangles, so it carries a large
//! lumped mass and weak cotangent weights, and the Laplacian gains one
//! low-frequency mode concentrated on it (eigenvalue about
//! `1 / height^2`). On the default biped at shot-noise strength 5, 52 of the
//! first 100 eigenfunctions are such modes (participation under 0.05,
//! `examples/localized.rs`; the null's lowest is 0.037), and the two bases
//! no longer correspond. fm builds its basis with every spike moved back to
//! the centroid of its ring; the mesh, its vertices and its connectivity are
//! otherwise kept, so the map is still one of Y's own vertices.
//!
//! A spike is an interior vertex whose distance to its neighbours' centroid
//! exceeds `ratio` times the mean length of its ring's edges (the edges
//! opposite it in its faces, which its own displacement does not lengthen).
//! On a smooth surface that distance is a curvature term, a small fraction
//! of the ring's edges.

use mesh_core::geometry::{self, Vec3};
use mesh_core::{Topology, TriMesh};

/// The centroid of the vertices `ring`.
fn centroid(p: &[Vec3], ring: &[u32]) -> Vec3 {
    let sum = ring
        .iter()
        .fold([0.0; 3], |c, &u| geometry::add(c, p[u as usize]));
    geometry::scale(sum, 1.0 / ring.len().max(1) as f64)
}

/// The length of the edge of `face` opposite its vertex `v`.
fn opposite_edge(p: &[Vec3], face: [u32; 3], v: usize) -> f64 {
    let [a, b, c] = face.map(|w| w as usize);
    let (s, t) = if a == v {
        (b, c)
    } else if b == v {
        (c, a)
    } else {
        (a, b)
    };
    geometry::dist(p[s], p[t])
}

/// For every vertex, its distance to the centroid of its neighbours over
/// the mean length of the edges opposite it (0 for a vertex without faces
/// and for a boundary vertex, whose open ring has its centroid off to one
/// side: it is never taken for a spike).
pub fn spike_ratios(mesh: &TriMesh, topo: &Topology) -> Vec<f64> {
    let p = mesh.positions();
    let boundary = topo.boundary_vertices();
    (0..mesh.n_vertices())
        .map(|v| {
            let ring = topo.vertex_neighbors.row(v);
            let faces = topo.vertex_faces.row(v);
            if ring.is_empty() || faces.is_empty() || boundary[v] {
                return 0.0;
            }
            let opposite: f64 = faces
                .iter()
                .map(|&f| opposite_edge(p, mesh.faces()[f as usize], v))
                .sum::<f64>()
                / faces.len() as f64;
            if opposite > 0.0 {
                geometry::dist(p[v], centroid(p, ring)) / opposite
            } else {
                0.0
            }
        })
        .collect()
}

/// The positions with every spike (ratio above `ratio`) moved to its
/// neighbours' centroid, and how many were moved; `None` when there are
/// none.
pub fn despiked(mesh: &TriMesh, topo: &Topology, ratio: f64) -> Option<(Vec<Vec3>, usize)> {
    let r = spike_ratios(mesh, topo);
    let p = mesh.positions();
    let mut out = p.to_vec();
    let mut moved = 0;
    for (v, &rv) in r.iter().enumerate() {
        if rv > ratio {
            out[v] = centroid(p, topo.vertex_neighbors.row(v));
            moved += 1;
        }
    }
    (moved > 0).then_some((out, moved))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::Spectral;
    use mesh_core::Shape;
    use mesh_core::shapes::icosphere;

    /// The sphere with vertices `spikes` pushed out along the radius by
    /// `height` times the mean edge length.
    fn spiky(spikes: &[usize], height: f64) -> (TriMesh, TriMesh) {
        let sphere = icosphere(4, 1.0);
        let h = sphere.mean_edge_length();
        let mut p = sphere.positions().to_vec();
        for &v in spikes {
            p[v] = geometry::scale(p[v], 1.0 + height * h);
        }
        let y = sphere.with_positions(p).unwrap();
        (sphere, y)
    }

    #[test]
    fn spikes_are_found_and_moved_back_and_nothing_else() {
        let spikes = [5, 400, 1234, 2000];
        let (sphere, y) = spiky(&spikes, 6.0);
        let topo = sphere.topology();
        // The smooth sphere: every vertex well under 1.
        let r0 = spike_ratios(&sphere, &topo);
        assert!(
            r0.iter().all(|&r| r < 0.2),
            "{:?}",
            r0.iter().fold(0.0f64, |a, &b| a.max(b))
        );
        assert!(despiked(&sphere, &topo, 4.0).is_none());
        let r = spike_ratios(&y, &topo);
        let found: Vec<usize> = (0..r.len()).filter(|&v| r[v] > 4.0).collect();
        assert_eq!(found, spikes);
        let (p, moved) = despiked(&y, &topo, 4.0).unwrap();
        assert_eq!(moved, 4);
        for v in 0..p.len() {
            let d = geometry::dist(p[v], sphere.positions()[v]);
            if spikes.contains(&v) {
                // Back to the ring's centroid, just inside the sphere.
                assert!(d < 0.01, "vertex {v} left {d} from the sphere");
            } else {
                assert_eq!(p[v], y.positions()[v]);
            }
        }
    }

    #[test]
    fn fm_reports_the_spikes_it_moved() {
        use mesh_core::Matcher;
        let (sphere, y) = spiky(&[5, 400, 1234, 2000], 6.0);
        let fm = crate::FmMatcher::new(crate::FmParams::default()).unwrap();
        let c = fm
            .correspond(
                &Shape::new("x", sphere),
                &Shape::new("y", y),
                &mesh_core::Cancel::never(),
            )
            .unwrap();
        let get = |name: &str| {
            c.diagnostics
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, v)| *v)
        };
        assert_eq!((get("spikes_x"), get("spikes_y")), (Some(0.0), Some(4.0)));
    }

    #[test]
    fn boundary_vertices_are_never_spikes() {
        // A 10 x 10 grid: a corner pulled far out along the diagonal, an
        // interior vertex raised off the plane; only the second is a spike.
        let g = mesh_core::shapes::grid(10, 10, 1.0);
        let topo = g.topology();
        let boundary = topo.boundary_vertices();
        let corner = (0..g.n_vertices()).find(|&v| boundary[v]).unwrap();
        let inner = (0..g.n_vertices())
            .find(|&v| {
                !boundary[v]
                    && topo
                        .vertex_neighbors
                        .row(v)
                        .iter()
                        .all(|&u| !boundary[u as usize])
            })
            .unwrap();
        let mut p = g.positions().to_vec();
        p[corner] = geometry::add(p[corner], [-8.0, -8.0, 0.0]);
        p[inner] = geometry::add(p[inner], [0.0, 0.0, 8.0]);
        let y = g.with_positions(p).unwrap();
        let r = spike_ratios(&y, &topo);
        assert_eq!(r[corner], 0.0);
        assert!(r[inner] > 4.0, "{}", r[inner]);
        assert_eq!(despiked(&y, &topo, 4.0).unwrap().1, 1);
    }

    #[test]
    fn the_despiked_basis_is_the_sphere_s() {
        // Spikes add low modes concentrated on them: the spectrum of the
        // spiky sphere below l = 3 is no longer 1 + 3 + 5 + 7 values of
        // l (l + 1) (area-normalised: times 4 pi), the despiked one is.
        let (_, y) = spiky(&[5, 400, 1234, 2000], 8.0);
        let count_below =
            |s: &Spectral, limit: f64| s.values.iter().filter(|&&l| l < limit).count();
        let limit = 4.0 * std::f64::consts::PI * 9.0; // between l = 2 (6) and 3 (12)
        let raw =
            Spectral::new(&Shape::new("y", y.clone()), 16, &mesh_core::Cancel::never()).unwrap();
        assert!(count_below(&raw, limit) > 9, "{:?}", raw.values);
        let topo = y.topology();
        let (p, _) = despiked(&y, &topo, 4.0).unwrap();
        let clean = Spectral::new(
            &Shape::new("y", y.with_positions(p).unwrap()),
            16,
            &mesh_core::Cancel::never(),
        )
        .unwrap();
        assert_eq!(count_below(&clean, limit), 9, "{:?}", clean.values);
        for (l, v) in [(1.0, 1), (2.0, 4)] {
            let want = 4.0 * std::f64::consts::PI * l * (l + 1.0);
            assert!(
                (clean.values[v] - want).abs() < 0.02 * want,
                "{:?}",
                clean.values
            );
        }
    }
}
