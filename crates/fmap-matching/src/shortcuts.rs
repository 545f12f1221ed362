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

/// The tubes of Y found from its own geometry, no map needed: rings of
/// faces around a crossing edge ([`tube_across`]) whose removal does not
/// split Y, that is handles, at most as many as Y has handles more than X
/// ([`Topology::genus`], from the Euler characteristic; nothing where
/// either is not an oriented manifold). On a shape of X's genus nothing is
/// found: every ring on a sphere splits it. Each tube is a list of faces.
pub fn handles(x: &Topology, y: &TriMesh, topo_y: &Topology) -> Vec<Vec<u32>> {
    let (Some(genus_x), Some(genus_y)) = (x.genus(), topo_y.genus()) else {
        return Vec::new();
    };
    let extra = (genus_y - genus_x).max(0) as usize;
    if extra == 0 {
        return Vec::new();
    }
    let rings: Vec<Vec<u32>> = (0..topo_y.edges.len() as u32)
        .into_par_iter()
        .filter_map(|e| tube_across(y, topo_y, e))
        .collect();
    let mut removed = vec![false; y.faces().len()];
    let pieces = face_pieces(topo_y, &removed);
    let mut out = Vec::new();
    for ring in rings {
        if out.len() == extra || ring.iter().any(|&f| removed[f as usize]) {
            continue;
        }
        for &f in &ring {
            removed[f as usize] = true;
        }
        if face_pieces(topo_y, &removed) == pieces {
            out.push(ring);
        } else {
            for &f in &ring {
                removed[f as usize] = false;
            }
        }
    }
    out
}

/// Pieces of the faces not `removed`, joined across shared edges.
fn face_pieces(topo: &Topology, removed: &[bool]) -> usize {
    let mut seen = removed.to_vec();
    let mut pieces = 0;
    let mut stack = Vec::new();
    for start in 0..seen.len() {
        if seen[start] {
            continue;
        }
        pieces += 1;
        seen[start] = true;
        stack.push(start);
        while let Some(f) = stack.pop() {
            for &g in &topo.face_edges[f] {
                for &h in topo.edge_faces.row(g as usize) {
                    if !seen[h as usize] {
                        seen[h as usize] = true;
                        stack.push(h as usize);
                    }
                }
            }
        }
    }
    pieces
}

/// Y without the faces of `tubes`, under the conditions of [`cut`].
pub fn without(y: &TriMesh, topo_y: &Topology, tubes: &[Vec<u32>]) -> Option<TriMesh> {
    let mut dropped = vec![false; y.faces().len()];
    for &f in tubes.iter().flatten() {
        dropped[f as usize] = true;
    }
    kept_faces(y, topo_y, &dropped)
}

impl FmMatcher {
    /// fm's map of Y without its extra handles ([`handles`]), or `None`
    /// where there are none to cut.
    pub(crate) fn without_handles(
        &self,
        null: &Shape,
        target: &Shape,
    ) -> Result<Option<Correspondence>, MatchError> {
        let (topo_x, topo_y) = (null.topology()?, target.topology()?);
        let tubes = handles(&topo_x, target.mesh(), &topo_y);
        if tubes.is_empty() {
            return Ok(None);
        }
        let Some(cut) = without(target.mesh(), &topo_y, &tubes) else {
            return Ok(None);
        };
        let cut = Shape::new(format!("{} without handles", target.name()), cut);
        let (out, _) = self.correspond_once(null, &cut)?;
        Ok(Some(out.with_diagnostic("handles_cut", tubes.len() as f64)))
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
        let (cut_out, cut_map) = self.correspond_once(null, &cut_y)?;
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

/// Faces of one tube at most: a tube of the topology class has six, and a
/// crossing edge whose spread passes this is not a tube's.
const TUBE_FACES: usize = 12;

/// A vertex lies on one side of a crossing edge when it is nearer one end
/// than the other by more than this share of the edge's length.
const SIDE_MARGIN: f64 = 0.1;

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
    kept_faces(y, topo_y, &dropped)
}

/// Y without the `dropped` faces, if every vertex keeps a face and Y keeps
/// its number of pieces.
fn kept_faces(y: &TriMesh, topo_y: &Topology, dropped: &[bool]) -> Option<TriMesh> {
    let faces: Vec<[u32; 3]> = y
        .faces()
        .iter()
        .zip(dropped)
        .filter(|(_, d)| !**d)
        .map(|(f, _)| *f)
        .collect();
    let mut used = vec![false; y.n_vertices()];
    for f in &faces {
        for &v in f {
            used[v as usize] = true;
        }
    }
    if used.contains(&false) {
        return None;
    }
    let mesh = TriMesh::new(y.positions().to_vec(), faces).ok()?;
    (mesh.topology().n_components() == topo_y.n_components()).then_some(mesh)
}

/// The faces of the tube that edge `e` of Y crosses, if it crosses one.
///
/// A map reveals some of a tube's edges, not always all, and a tube cut in
/// part is still a handle. So from `e = (u, v)` the tube spreads over the
/// faces joined by edges that cross between the two sides (one end
/// clearly nearer `u` in space, the other clearly nearer `v`, no longer
/// than twice `e`). It is a tube if it closes within `TUBE_FACES` faces
/// into a ring whose two rims lie one on each side (every edge of its
/// border has both ends on one side, and both sides have some): the
/// border of the faces around an edge that runs along the surface passes
/// through vertices about halfway between its ends.
pub fn tube_across(y: &TriMesh, topo_y: &Topology, e: u32) -> Option<Vec<u32>> {
    let py = y.positions();
    let [u, v] = topo_y.edges[e as usize];
    let (pu, pv) = (py[u as usize], py[v as usize]);
    let span = dist(pu, pv);
    // +1 nearer `u`, -1 nearer `v`, 0 about halfway.
    let side = |w: u32| {
        let nearer_u = dist(py[w as usize], pv) - dist(py[w as usize], pu);
        if nearer_u.abs() <= SIDE_MARGIN * span {
            0
        } else {
            nearer_u.signum() as i32
        }
    };
    let crosses = |g: u32| {
        let [a, b] = topo_y.edges[g as usize];
        side(a) * side(b) < 0 && dist(py[a as usize], py[b as usize]) <= 2.0 * span
    };
    let mut tube: Vec<u32> = topo_y.edge_faces.row(e as usize).to_vec();
    let mut next = 0;
    while next < tube.len() {
        if tube.len() > TUBE_FACES {
            return None;
        }
        let f = tube[next] as usize;
        next += 1;
        for &g in &topo_y.face_edges[f] {
            if crosses(g) {
                for &h in topo_y.edge_faces.row(g as usize) {
                    if !tube.contains(&h) {
                        tube.push(h);
                    }
                }
            }
        }
    }
    // The border: edges of the tube's faces with one face in the tube.
    let mut rims = [false; 2];
    for &f in &tube {
        for &g in &topo_y.face_edges[f as usize] {
            let inside = topo_y
                .edge_faces
                .row(g as usize)
                .iter()
                .filter(|h| tube.contains(h))
                .count();
            if inside == 1 {
                let [a, b] = topo_y.edges[g as usize];
                match (side(a), side(b)) {
                    (1, 1) => rims[0] = true,
                    (-1, -1) => rims[1] = true,
                    _ => return None,
                }
            }
        }
    }
    (rims[0] && rims[1]).then_some(tube)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::geometry::Vec3;
    use mesh_core::shapes;

    const N: u32 = 8;

    /// Two unit squares of a grid, one above the other `gap` apart, the
    /// vertices of the upper `(N + 1)^2` after the lower's; the lower's
    /// faces turn towards the upper, the upper's towards the lower (as the
    /// two sides of a fold).
    fn two_sheets(gap: f64) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut positions = Vec::new();
        let mut faces = Vec::new();
        for sheet in 0..2u32 {
            let base = positions.len() as u32;
            for j in 0..=N {
                for i in 0..=N {
                    let (x, y) = (f64::from(i) / f64::from(N), f64::from(j) / f64::from(N));
                    positions.push([x, y, f64::from(sheet) * gap]);
                }
            }
            let at = |i: u32, j: u32| base + j * (N + 1) + i;
            for j in 0..N {
                for i in 0..N {
                    let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                    if sheet == 0 {
                        faces.push([a, b, c]);
                        faces.push([a, c, d]);
                    } else {
                        faces.push([a, c, b]);
                        faces.push([a, d, c]);
                    }
                }
            }
        }
        (positions, faces)
    }

    /// `faces` with the face `f` of the lower sheet and its twin above
    /// replaced by a tube of six faces between their corners.
    fn welded(faces: &[[u32; 3]], f: usize) -> Vec<[u32; 3]> {
        let side = (N + 1) * (N + 1);
        let twin = f + (2 * N * N) as usize;
        let a = faces[f];
        assert_eq!(faces[twin], [a[0], a[2], a[1]].map(|v| v + side));
        let b = a.map(|v| v + side);
        let mut out: Vec<[u32; 3]> = faces
            .iter()
            .enumerate()
            .filter(|&(g, _)| g != f && g != twin)
            .map(|(_, &g)| g)
            .collect();
        for k in 0..3 {
            let l = (k + 1) % 3;
            out.push([a[k], a[l], b[l]]);
            out.push([a[k], b[l], b[k]]);
        }
        out
    }

    #[test]
    fn the_tube_across_a_gap_is_found_and_cut_and_nothing_else() {
        // X: the two sheets a quarter apart joined along x = 0 by a band,
        // so that points near x = 1 lie a quarter apart in space and nearly
        // two apart along X.
        let (positions, mut faces) = two_sheets(0.25);
        let side = (N + 1) * (N + 1);
        for j in 0..N {
            let (a0, a1) = (j * (N + 1), (j + 1) * (N + 1));
            faces.push([a0, a1, a1 + side]);
            faces.push([a0, a1 + side, a0 + side]);
        }
        let x = TriMesh::new(positions.clone(), faces.clone()).unwrap_or_else(|e| panic!("{e}"));
        // Y: a face near x = 1 and its twin replaced by a tube.
        let f = (2 * (4 * N + 6)) as usize;
        let y = TriMesh::new(positions, welded(&faces, f)).unwrap_or_else(|e| panic!("{e}"));
        let (topo_x, topo_y) = (x.topology(), y.topology());
        assert_eq!((topo_x.genus(), topo_y.genus()), (Some(0), Some(1)));
        let identity: Vec<u32> = (0..y.n_vertices() as u32).collect();
        let found = shortcut_edges(&x, &topo_x, &y, &topo_y, &identity, 4.0);
        let across: Vec<[u32; 2]> = found.iter().map(|&e| topo_y.edges[e as usize]).collect();
        assert!(!across.is_empty());
        for [u, v] in across {
            assert!((u < side) != (v < side), "{u} {v}");
        }
        // Y cut is X without the two faces the tube replaced, from any
        // one of the edges found.
        let expected: Vec<[u32; 3]> = welded(&faces, f)[..faces.len() - 2].to_vec();
        for &e in &found {
            let cut_y = cut(&y, &topo_y, &[e]).unwrap_or_else(|| panic!("not cut"));
            assert_eq!(cut_y.faces(), expected.as_slice());
        }
        // X under the identity has no shortcut.
        assert!(shortcut_edges(&x, &topo_x, &x, &topo_x, &identity, 4.0).is_empty());
        // Without a map: Y has one handle more than X, the tube.
        let tubes = handles(&topo_x, &y, &topo_y);
        assert_eq!(tubes.len(), 1);
        let cut_y = without(&y, &topo_y, &tubes).unwrap_or_else(|| panic!("not cut"));
        assert_eq!(cut_y.faces(), expected.as_slice());
        assert!(handles(&topo_x, &x, &topo_x).is_empty());
    }

    #[test]
    fn an_edge_along_the_surface_is_not_cut() {
        // On a sphere the faces between the two sides of an edge run all
        // round it: no tube.
        let mesh = shapes::icosphere(3, 1.0);
        let topo = mesh.topology();
        let cut_mesh = cut(&mesh, &topo, &[0, 100, 500]).unwrap_or_else(|| panic!("not cut"));
        assert_eq!(cut_mesh.faces(), mesh.faces());
    }

    #[test]
    fn a_cut_that_would_split_the_shape_is_refused() {
        // The two sheets held together by a tube alone.
        let (positions, faces) = two_sheets(0.25);
        let f = (2 * (4 * N + 6)) as usize;
        let y = TriMesh::new(positions, welded(&faces, f)).unwrap_or_else(|e| panic!("{e}"));
        let topo = y.topology();
        let side = (N + 1) * (N + 1);
        let across = (0..topo.edges.len() as u32)
            .find(|&e| {
                let [u, v] = topo.edges[e as usize];
                (u < side) != (v < side)
            })
            .unwrap_or_else(|| panic!("no tube"));
        assert_eq!(tube_across(&y, &topo, across).map(|t| t.len()), Some(6));
        assert!(cut(&y, &topo, &[across]).is_none());
    }
}
