//! Shortcuts: a change of topology read off the map, and cut away.
//!
//! A weld (the topology class) joins two parts of Y that lie close in
//! space but far apart along the surface by a tube of faces. The tube is
//! a handle, and Y's low eigenfunctions follow the shortcut it makes, so
//! the whole map can bend towards it. Under a map that is right away from
//! the welds, the tubes show themselves: their edges join vertices whose
//! images lie close in space on X but far apart along X's edges. Y
//! without the faces of those edges has small holes where it had handles,
//! which its basis hardly sees, and fm matches it again.

use crate::FmMatcher;
use geodesics::Dijkstra;
use mesh_core::geometry::dist;
use mesh_core::handles::{matched_without_extra_handles, tube_across, without_faces};
use mesh_core::mesh::mean_edge_length;
use mesh_core::{Correspondence, MatchError, Shape, Topology, TriMesh};
use rayon::prelude::*;
use std::collections::HashMap;

/// The edges of Y (indices into `topo_y.edges`) that `map` (Y to X) sends
/// across a shortcut: their ends' images lie within `2 l` of each other in
/// space but farther than `ratio * l` apart along X's edges, where `l` is
/// the edge's length (Y scaled to X's area) or X's mean edge, whichever is
/// longer. Images farther apart in space are a tear of the map, not a
/// shortcut ([`crate::tears`]).
pub fn shortcut_edges(
    x: &TriMesh,
    topo_x: &Topology,
    y: &TriMesh,
    topo_y: &Topology,
    map: &[u32],
    ratio: f64,
) -> Vec<u32> {
    let scale = (x.area() / y.area().max(f64::MIN_POSITIVE)).sqrt();
    let (px, py) = (x.positions(), y.positions());
    let edge_x = mean_edge_length(px, &topo_x.edges);
    let graph = Dijkstra::new(x, topo_x);
    topo_y
        .edges
        .par_iter()
        .enumerate()
        .map_init(HashMap::new, |scratch, (e, &[u, v])| {
            let (a, b) = (map[u as usize], map[v as usize]);
            if a == b {
                return None;
            }
            let l = (scale * dist(py[u as usize], py[v as usize])).max(edge_x);
            let apart_in_space = dist(px[a as usize], px[b as usize]);
            let across = apart_in_space <= 2.0 * l && !graph.within(a, b, ratio * l, scratch);
            across.then_some(e as u32)
        })
        .flatten()
        .collect()
}

impl FmMatcher {
    /// fm's map of Y without its extra handles
    /// ([`mesh_core::handles::matched_without_extra_handles`]), or `None`
    /// where there are none to cut.
    pub(crate) fn without_handles(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Option<Correspondence>, MatchError> {
        matched_without_extra_handles(null, target, |cut_y| {
            Ok(self.correspond_once(null, cut_y, cancel)?.0)
        })
    }

    /// `out` (vertex map `map`), or fm's map of Y without the tubes that
    /// `map` crosses ([`shortcut_edges`], [`cut`]) where that one is less
    /// distorted.
    pub(crate) fn without_shortcuts(
        &self,
        null: &Shape,
        target: &Shape,
        out: Correspondence,
        map: Vec<u32>,
        cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        let ratio = self.params().shortcut_ratio;
        let (topo_x, topo_y) = (null.topology()?, target.topology()?);
        let edges = shortcut_edges(null.mesh(), &topo_x, target.mesh(), &topo_y, &map, ratio);
        let found = edges.len() as f64;
        let Some(cut_y) = (!edges.is_empty())
            .then(|| cut(target.mesh(), &topo_y, &edges))
            .flatten()
        else {
            return Ok(out
                .with_diagnostic("shortcut_edges", found)
                .with_diagnostic("shortcuts_cut", 0.0));
        };
        let cut_y = Shape::new(format!("{} without shortcuts", target.name()), cut_y);
        let (cut_out, cut_map) = self.correspond_once(null, &cut_y, cancel)?;
        // Both maps judged on the shape without the shortcuts, where
        // geodesics are those of the shape before the weld.
        let y = self.prepared(&cut_y)?;
        let probe = &y.sample[..self.params().distortion_points.min(y.sample.len())];
        let images: Vec<Vec<u32>> = [&map, &cut_map]
            .iter()
            .map(|m| probe.iter().map(|&v| m[v as usize]).collect())
            .collect();
        let d = crate::distortion::of_maps(null, &cut_y, probe, &images)?;
        let kept = if d[1] < d[0] { cut_out } else { out };
        Ok(kept
            .with_diagnostic("shortcut_edges", found)
            .with_diagnostic("shortcuts_cut", 1.0)
            .with_diagnostic("shortcut_distortion_before", d[0])
            .with_diagnostic("shortcut_distortion_after", d[1]))
    }
}

/// Y without the tubes that `edges` cross ([`tube_across`]), if every
/// vertex keeps a face and Y keeps its number of pieces; `None` otherwise
/// (the cut would leave loose vertices or split Y, and the basis of such a
/// shape is not Y's).
pub fn cut(y: &TriMesh, topo_y: &Topology, edges: &[u32]) -> Option<TriMesh> {
    let mut dropped = vec![false; y.faces().len()];
    for &e in edges {
        for f in tube_across(y, topo_y, e).unwrap_or_default() {
            dropped[f as usize] = true;
        }
    }
    without_faces(y, topo_y, &dropped)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;
    use test_kit::welds;

    fn mesh(positions: Vec<[f64; 3]>, faces: Vec<[u32; 3]>) -> TriMesh {
        TriMesh::new(positions, faces).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn the_map_shows_the_welds_tube_and_any_edge_of_it_cuts_it() {
        // X: the fold, whose points near x = 1 lie a quarter apart in
        // space and nearly two apart along X; Y: X welded there.
        let (positions, faces) = welds::fold(0.25);
        let x = mesh(positions.clone(), faces.clone());
        let welded = welds::weld(&faces, welds::FAR_FACE);
        let y = mesh(positions, welded.clone());
        let (topo_x, topo_y) = (x.topology(), y.topology());
        let identity: Vec<u32> = (0..y.n_vertices() as u32).collect();
        let found = shortcut_edges(&x, &topo_x, &y, &topo_y, &identity, 4.0);
        assert!(!found.is_empty());
        for &e in &found {
            let [u, v] = topo_y.edges[e as usize];
            assert!(welds::joins_the_sheets([u, v]), "{u} {v}");
            // Y cut from any one edge found is X without the two faces the
            // tube replaced.
            let cut_y = cut(&y, &topo_y, &[e]).unwrap_or_else(|| panic!("not cut"));
            assert_eq!(cut_y.faces(), &welded[..welded.len() - 6]);
        }
        // X under the identity has no shortcut.
        assert!(shortcut_edges(&x, &topo_x, &x, &topo_x, &identity, 4.0).is_empty());
    }

    #[test]
    fn an_edge_along_the_surface_is_not_cut() {
        // On a sphere the faces between the two sides of an edge run all
        // round it: no tube.
        let sphere = shapes::icosphere(3, 1.0);
        let topo = sphere.topology();
        let cut_sphere = cut(&sphere, &topo, &[0, 100, 500]).unwrap_or_else(|| panic!("not cut"));
        assert_eq!(cut_sphere.faces(), sphere.faces());
    }

    #[test]
    fn a_cut_that_would_split_the_shape_is_refused() {
        // The two sheets held together by the tube alone.
        let (positions, faces) = welds::two_sheets(0.25);
        let y = mesh(positions, welds::weld(&faces, welds::FAR_FACE));
        let topo = y.topology();
        let across = (0..topo.edges.len() as u32)
            .find(|&e| welds::joins_the_sheets(topo.edges[e as usize]))
            .unwrap_or_else(|| panic!("no tube"));
        assert!(cut(&y, &topo, &[across]).is_none());
    }
}
