//! Extrinsic mirror symmetry: the map `v -> nearest vertex to reflect(v)` of a
//! shape that is mirror-symmetric about a coordinate plane.
//!
//! The plane is `x_axis = c` with `c` the mean vertex coordinate along the axis
//! (on the plane for a vertex set that is exactly symmetric). Each vertex is
//! reflected and matched to its nearest vertex with a kd-tree. The report says
//! how good the map is: the fraction of vertices `v` with `map[map[v]] = v`
//! (1 for an exact symmetry), whether the map is a bijection, the largest
//! distance between a reflected vertex and its match, and the largest change of an
//! edge's length under the map, both relative to the mean edge length.

use crate::error::{MeshError, Result};
use crate::knn::NearestNeighbors;
use crate::mesh::TriMesh;
use crate::topology::Topology;

/// A coordinate axis (a mirror plane is perpendicular to it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// The first coordinate, `x`.
    X,
    /// The second, `y`.
    Y,
    /// The third, `z`.
    Z,
}

impl Axis {
    /// The coordinate's index, 0 to 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

impl std::str::FromStr for Axis {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "x" => Ok(Axis::X),
            "y" => Ok(Axis::Y),
            "z" => Ok(Axis::Z),
            _ => Err(format!("`{s}` is not an axis (x, y or z)")),
        }
    }
}

/// How far `mesh` reflected in the plane through its centroid
/// perpendicular to `axis` lies from itself: the mean distance from each
/// reflected vertex to the nearest vertex, in mean edge lengths (near zero
/// for a shape symmetric about that plane).
pub fn mirror_gap(mesh: &TriMesh, axis: Axis) -> f64 {
    let tree = NearestNeighbors::from_points3(mesh.positions());
    let (_, hits) = reflected_nearest(mesh, &tree, axis);
    let total: f64 = hits.iter().map(|h| h.1.sqrt()).sum();
    total / hits.len().max(1) as f64 / mesh.mean_edge_length()
}

/// The plane through the centroid perpendicular to `axis` (its position
/// along the axis), and for each vertex reflected in it the nearest vertex
/// of `tree` (over `mesh`'s vertices) with its squared distance.
fn reflected_nearest(
    mesh: &TriMesh,
    tree: &NearestNeighbors,
    axis: Axis,
) -> (f64, Vec<(u32, f64)>) {
    let k = axis.index();
    let p = mesh.positions();
    let plane = p.iter().map(|q| q[k]).sum::<f64>() / p.len().max(1) as f64;
    let queries: Vec<f64> = p
        .iter()
        .flat_map(|q| {
            let mut r = *q;
            r[k] = 2.0 * plane - r[k];
            r
        })
        .collect();
    (plane, tree.nearest_batch(&queries))
}

/// Quality of a mirror map.
#[derive(Clone, Debug, PartialEq)]
pub struct SymmetryReport {
    /// The reflected axis.
    pub axis: Axis,
    /// Position of the mirror plane along the axis.
    pub plane: f64,
    /// Fraction of vertices in 2-cycles or fixed points of the map.
    pub involution_fraction: f64,
    /// Whether the map is a permutation.
    pub bijective: bool,
    /// Largest distance from a reflected vertex to its match, over the mean edge length.
    pub max_residual: f64,
    /// Largest `| |m(a) m(b)| - |a b| |` over the edges `ab`, over the mean edge length.
    pub max_edge_residual: f64,
}

/// A mirror map with its report.
#[derive(Clone, Debug, PartialEq)]
pub struct MirrorMap {
    /// `map[v]`: the vertex symmetric to `v`.
    pub map: Vec<u32>,
    /// How good it is.
    pub report: SymmetryReport,
}

/// The mirror map of `mesh` about the plane perpendicular to `axis`; with `None`,
/// the axis whose map has the largest involution fraction. Fails with
/// [`MeshError::NotSymmetric`] when fewer than `min_involution` of the vertices
/// (for example 0.9) are in 2-cycles or fixed points.
pub fn mirror_map(mesh: &TriMesh, axis: Option<Axis>, min_involution: f64) -> Result<MirrorMap> {
    let topo = Topology::new(mesh);
    let tree = NearestNeighbors::from_points3(mesh.positions());
    let h = crate::mesh::mean_edge_length(mesh.positions(), &topo.edges);
    let (first, others) = match axis {
        Some(a) => (a, &[][..]),
        None => (Axis::X, &[Axis::Y, Axis::Z][..]),
    };
    let mut best = map_about(mesh, &topo, &tree, first, h);
    for &a in others {
        let m = map_about(mesh, &topo, &tree, a, h);
        if m.report.involution_fraction > best.report.involution_fraction {
            best = m;
        }
    }
    if best.report.involution_fraction < min_involution {
        return Err(MeshError::NotSymmetric {
            axis: best.report.axis.index(),
            twins: best.report.involution_fraction,
            needed: min_involution,
        });
    }
    Ok(best)
}

fn map_about(
    mesh: &TriMesh,
    topo: &Topology,
    tree: &NearestNeighbors,
    axis: Axis,
    h: f64,
) -> MirrorMap {
    let p = mesh.positions();
    let n = p.len();
    let (plane, hits) = reflected_nearest(mesh, tree, axis);
    let map: Vec<u32> = hits.iter().map(|h| h.0).collect();
    let max_residual = hits.iter().map(|h| h.1.sqrt()).fold(0.0, f64::max) / h;
    let invol = (0..n)
        .filter(|&v| map[map[v] as usize] as usize == v)
        .count();
    let mut seen = vec![false; n];
    let mut bijective = true;
    for &m in &map {
        if std::mem::replace(&mut seen[m as usize], true) {
            bijective = false;
        }
    }
    let max_edge_residual = topo
        .edges
        .iter()
        .map(|e| {
            let (a, b) = (e[0] as usize, e[1] as usize);
            let d0 = crate::geometry::dist(p[a], p[b]);
            let d1 = crate::geometry::dist(p[map[a] as usize], p[map[b] as usize]);
            (d1 - d0).abs()
        })
        .fold(0.0, f64::max)
        / h;
    MirrorMap {
        map,
        report: SymmetryReport {
            axis,
            plane,
            involution_fraction: invol as f64 / n as f64,
            bijective,
            max_residual,
            max_edge_residual,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mirror_gap_is_zero_across_a_plane_of_symmetry_and_not_across_others() {
        // A sphere, and the sphere with its cap above z = 0.5 moved up.
        let sphere = crate::shapes::icosphere(3, 1.0);
        assert!(mirror_gap(&sphere, Axis::X) < 1e-9);
        let mut p = sphere.positions().to_vec();
        for q in &mut p {
            if q[2] > 0.5 {
                q[2] += 1.0;
            }
        }
        let bumped = sphere.with_positions(p).unwrap();
        assert!(mirror_gap(&bumped, Axis::X) < 1e-9);
        let gap = mirror_gap(&bumped, Axis::Z);
        assert!(gap > 1.0, "{gap}");
    }
    use crate::shapes;

    #[test]
    fn sphere_is_symmetric_about_every_axis() {
        let m = shapes::icosphere(3, 2.0);
        for a in [Axis::X, Axis::Y, Axis::Z] {
            let mm = mirror_map(&m, Some(a), 0.99).unwrap();
            assert_eq!(mm.report.involution_fraction, 1.0);
            assert!(mm.report.bijective);
            assert!(mm.report.max_residual < 1e-9);
            assert!(mm.report.max_edge_residual < 1e-9);
            for v in 0..m.n_vertices() {
                let q = m.positions()[mm.map[v] as usize];
                let p = m.positions()[v];
                assert!((q[a.index()] + p[a.index()]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn asymmetric_shape_is_refused() {
        let g = shapes::grid(6, 6, 1.0);
        let mut p = g.positions().to_vec();
        for (i, q) in p.iter_mut().enumerate() {
            q[2] = (i as f64 * 1.7).sin();
        }
        let m = g.with_positions(p).unwrap();
        assert!(matches!(
            mirror_map(&m, Some(Axis::Z), 0.9),
            Err(MeshError::NotSymmetric { .. })
        ));
    }
}
