//! A shape's extra handles, found from its own geometry and cut away.
//!
//! A weld (the topology class) joins two parts of a shape that lie close
//! in space but far apart along the surface by a tube of faces. Each tube
//! is a handle: the Euler characteristic counts them ([`Topology::genus`]),
//! and the shape's low eigenfunctions follow the shortcut it makes, which
//! bends every spectral map towards it. Without the tube's faces the shape
//! has two small holes where it had a handle, which its basis hardly sees.
//! The cut keeps every vertex, so a map of the cut shape is a map of the
//! shape.

use crate::geometry::dist;
use crate::{CacheKey, Correspondence, MatchError, Shape, Topology, TriMesh};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;

/// Faces of one tube at most: a tube of the topology class has six, and a
/// crossing edge whose spread passes this is not a tube's.
const TUBE_FACES: usize = 12;

/// A vertex lies on one side of a crossing edge when it is nearer one end
/// than the other by more than this share of the edge's length.
const SIDE_MARGIN: f64 = 0.1;

/// The tubes of Y that are handles it has beyond X's genus: rings of faces
/// around a crossing edge ([`tube_across`]) whose removal leaves Y in as
/// many pieces, the smallest first, at most as many as Y has handles more
/// than X. Nothing where Y has X's genus (every ring on a sphere splits
/// it) or where either is not an oriented manifold (no genus). Each tube
/// is a list of faces, the tubes disjoint.
pub fn extra_handles(x: &Topology, y: &TriMesh, topo_y: &Topology) -> Vec<Vec<u32>> {
    let (Some(genus_x), Some(genus_y)) = (x.genus(), topo_y.genus()) else {
        return Vec::new();
    };
    let extra = (genus_y - genus_x).max(0) as usize;
    if extra == 0 {
        return Vec::new();
    }
    let mut rings: Vec<Vec<u32>> = (0..topo_y.edges.len() as u32)
        .into_par_iter()
        .filter_map(|e| tube_across(y, topo_y, e))
        .collect();
    rings.extend(tubes_between_rims(y, topo_y));
    // Smallest first: where a weld bridges a gap narrower than its faces,
    // a ring of part of the tube and the faces beside one rim also passes
    // through the handle, and taken first it would leave the tube's other
    // faces, and their shortcut, in place.
    rings.sort_by_key(Vec::len);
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

/// Tubes of six faces between two triangles of edges that bound no face
/// (the rims a weld leaves where it took a face away on either side),
/// each face's corners on both rims and each rim edge in one face: the
/// weld's tube whatever the width of the gap it bridges, where
/// [`tube_across`] tells the sides apart only across a gap wider than the
/// faces beside it.
pub fn tubes_between_rims(y: &TriMesh, topo_y: &Topology) -> Vec<Vec<u32>> {
    // Triangles of edges without a face: each edge's ends' common
    // neighbours beyond both that no face of the edge has as a corner.
    let mut rims: Vec<[u32; 3]> = Vec::new();
    for (e, &[a, b]) in topo_y.edges.iter().enumerate() {
        let (na, nb) = (
            topo_y.vertex_neighbors.row(a as usize),
            topo_y.vertex_neighbors.row(b as usize),
        );
        let faces_of_ab = topo_y.edge_faces.row(e);
        for &c in na.iter().filter(|&&c| c > b) {
            let a_face = faces_of_ab
                .iter()
                .any(|&f| y.faces()[f as usize].contains(&c));
            if nb.binary_search(&c).is_ok() && !a_face {
                rims.push([a, b, c]);
            }
        }
    }
    if rims.len() < 2 {
        return Vec::new();
    }
    let mut rims_of: HashMap<u32, Vec<usize>> = HashMap::new();
    for (r, rim) in rims.iter().enumerate() {
        for &v in rim {
            rims_of.entry(v).or_default().push(r);
        }
    }
    let mut between: HashMap<(usize, usize), Vec<u32>> = HashMap::new();
    for (f, face) in y.faces().iter().enumerate() {
        let mut near: Vec<usize> = face
            .iter()
            .filter_map(|v| rims_of.get(v))
            .flatten()
            .copied()
            .collect();
        near.sort_unstable();
        near.dedup();
        for (i, &r) in near.iter().enumerate() {
            for &q in &near[i + 1..] {
                let (on_r, on_q) = (|v: &u32| rims[r].contains(v), |v: &u32| rims[q].contains(v));
                if rims[r].iter().all(|v| !on_q(v))
                    && face.iter().all(|v| on_r(v) || on_q(v))
                    && face.iter().any(on_r)
                    && face.iter().any(on_q)
                {
                    between.entry((r, q)).or_default().push(f as u32);
                }
            }
        }
    }
    let mut tubes: Vec<((usize, usize), Vec<u32>)> = between
        .into_iter()
        .filter(|((r, q), tube)| {
            let edges_of = |t: [u32; 3]| [[t[0], t[1]], [t[1], t[2]], [t[0], t[2]]];
            tube.len() == 6
                && edges_of(rims[*r])
                    .iter()
                    .chain(&edges_of(rims[*q]))
                    .all(|e| {
                        let in_faces = tube.iter().filter(|&&f| {
                            let face = y.faces()[f as usize];
                            face.contains(&e[0]) && face.contains(&e[1])
                        });
                        in_faces.count() == 1
                    })
        })
        .collect();
    // The hash map's order is not the same from run to run.
    tubes.sort_unstable();
    tubes.into_iter().map(|(_, tube)| tube).collect()
}

/// Y without the faces of `tubes`, under the conditions of
/// [`without_faces`].
pub fn without_tubes(y: &TriMesh, topo_y: &Topology, tubes: &[Vec<u32>]) -> Option<TriMesh> {
    let mut dropped = vec![false; y.faces().len()];
    for &f in tubes.iter().flatten() {
        dropped[f as usize] = true;
    }
    without_faces(y, topo_y, &dropped)
}

/// Y without the `dropped` faces, if every vertex keeps a face and Y keeps
/// its number of pieces; `None` otherwise (the cut would leave loose
/// vertices or split Y, and the basis of such a shape is not Y's).
pub fn without_faces(y: &TriMesh, topo_y: &Topology, dropped: &[bool]) -> Option<TriMesh> {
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

/// A target without the handles it has beyond its null's genus: the cut
/// shape and how many tubes were cut, or `None` where there is nothing to
/// cut. Cached in the target (by the null's genus), so every method that
/// cuts shares the cut shape and what it caches.
pub fn without_extra_handles(
    null: &Shape,
    target: &Shape,
) -> Result<Option<Arc<(Shape, usize)>>, MatchError> {
    let topo_x = null.topology()?;
    let Some(null_genus) = topo_x.genus() else {
        return Ok(None);
    };
    let cut = target.cached(HandlesKey { null_genus }, |_| {
        let topo_y = target.topology()?;
        let tubes = extra_handles(&topo_x, target.mesh(), &topo_y);
        if tubes.is_empty() {
            return Ok(None);
        }
        Ok(without_tubes(target.mesh(), &topo_y, &tubes).map(|mesh| {
            let name = format!("{} without handles", target.name());
            Arc::new((Shape::new(name, mesh), tubes.len()))
        }))
    })?;
    Ok(cut.as_ref().clone())
}

/// `correspond` (a method's steps) run on the target without its extra
/// handles ([`without_extra_handles`]), with how many were cut as the
/// diagnostic `handles_cut`; `None` where there is nothing to cut.
pub fn matched_without_extra_handles(
    null: &Shape,
    target: &Shape,
    correspond: impl FnOnce(&Shape) -> Result<Correspondence, MatchError>,
) -> Result<Option<Correspondence>, MatchError> {
    let Some(cut) = without_extra_handles(null, target)? else {
        return Ok(None);
    };
    let (cut_y, tubes) = &*cut;
    let out = correspond(cut_y)?;
    Ok(Some(out.with_diagnostic("handles_cut", *tubes as f64)))
}

/// The cache key of a target cut down to its null's genus.
#[derive(Debug, Hash, PartialEq, Eq)]
struct HandlesKey {
    null_genus: i64,
}

impl CacheKey for HandlesKey {
    type Value = Option<Arc<(Shape, usize)>>;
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

/// The faces of the tube that edge `e` of Y crosses, if it crosses one.
///
/// A tube cut in part is still a handle, and a map may reveal only some of
/// a tube's edges. So from `e = (u, v)` the tube spreads over the faces
/// joined by edges that cross between the two sides (one end clearly
/// nearer `u` in space, the other clearly nearer `v`, no longer than twice
/// `e`). It is a tube if it closes within `TUBE_FACES` faces into a ring
/// whose two rims lie one on each side (every edge of its border has both
/// ends on one side, and both sides have some): the border of the faces
/// around an edge that runs along the surface passes through vertices
/// about halfway between its ends.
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
    use crate::shapes;
    use test_kit::welds;

    fn mesh((positions, faces): (Vec<[f64; 3]>, Vec<[u32; 3]>)) -> TriMesh {
        TriMesh::new(positions, faces).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn the_welds_tube_is_the_one_extra_handle_and_cutting_it_gives_the_fold_back() {
        let (positions, faces) = welds::fold(0.25);
        let x = mesh((positions.clone(), faces.clone()));
        let welded = welds::weld(&faces, welds::FAR_FACE);
        let y = mesh((positions, welded.clone()));
        let (topo_x, topo_y) = (x.topology(), y.topology());
        assert_eq!((topo_x.genus(), topo_y.genus()), (Some(0), Some(1)));
        let tubes = extra_handles(&topo_x, &y, &topo_y);
        assert_eq!(tubes.len(), 1);
        assert_eq!(tubes[0].len(), 6);
        // The tube is the six faces the weld appended last.
        let cut = without_tubes(&y, &topo_y, &tubes).unwrap_or_else(|| panic!("not cut"));
        assert_eq!(cut.faces(), &welded[..welded.len() - 6]);
        assert_eq!(cut.topology().genus(), Some(0));
        // X has X's genus: nothing to cut.
        assert!(extra_handles(&topo_x, &x, &topo_x).is_empty());
    }

    #[test]
    fn a_weld_across_a_gap_narrower_than_its_faces_is_found_by_its_rims() {
        // A fiftieth of the sheet apart, the faces an eighth wide: no
        // vertex of a rim is clearly nearer one end of a strut.
        let (positions, faces) = welds::fold(0.02);
        let x = mesh((positions.clone(), faces.clone()));
        let welded = welds::weld(&faces, welds::FAR_FACE);
        let y = mesh((positions, welded.clone()));
        let (topo_x, topo_y) = (x.topology(), y.topology());
        // The tube's struts: the edges between the welded face's corners
        // and their twins above.
        let rim = faces[welds::FAR_FACE];
        let struts = (0..topo_y.edges.len() as u32).filter(|&e| {
            let [u, v] = topo_y.edges[e as usize];
            v >= welds::SHEET_VERTICES
                && rim.contains(&u)
                && rim.contains(&(v - welds::SHEET_VERTICES))
        });
        assert_eq!(struts.clone().count(), 6);
        assert!(
            struts
                .clone()
                .all(|e| tube_across(&y, &topo_y, e).is_none())
        );
        let mut tube = tubes_between_rims(&y, &topo_y);
        assert_eq!(tube.len(), 1);
        tube[0].sort_unstable();
        let last: Vec<u32> = (welded.len() as u32 - 6..welded.len() as u32).collect();
        assert_eq!(tube[0], last);
        assert_eq!(extra_handles(&topo_x, &y, &topo_y).len(), 1);
        assert!(tubes_between_rims(&x, &topo_x).is_empty());
    }

    #[test]
    fn the_cut_shape_is_cached_in_the_target() {
        let (positions, faces) = welds::fold(0.25);
        let null = Shape::new("fold", mesh((positions.clone(), faces.clone())));
        let target = Shape::new(
            "welded",
            mesh((positions, welds::weld(&faces, welds::FAR_FACE))),
        );
        let cut = without_extra_handles(&null, &target)
            .unwrap_or_else(|e| panic!("{e}"))
            .unwrap_or_else(|| panic!("not cut"));
        assert_eq!(cut.1, 1);
        assert_eq!(cut.0.mesh().n_vertices(), target.mesh().n_vertices());
        let again = without_extra_handles(&null, &target)
            .unwrap_or_else(|e| panic!("{e}"))
            .unwrap_or_else(|| panic!("not cut"));
        assert!(Arc::ptr_eq(&cut, &again));
        assert!(
            without_extra_handles(&null, &null)
                .unwrap_or_else(|e| panic!("{e}"))
                .is_none()
        );
    }

    #[test]
    fn the_ring_around_an_edge_along_a_sphere_is_no_tube() {
        let sphere = shapes::icosphere(3, 1.0);
        let topo = sphere.topology();
        for e in [0, 100, 500] {
            assert_eq!(tube_across(&sphere, &topo, e), None);
        }
    }

    #[test]
    fn a_tube_holding_two_pieces_together_is_found_but_not_cut() {
        // The two sheets held together by the tube alone.
        let (positions, faces) = welds::two_sheets(0.25);
        let y = mesh((positions, welds::weld(&faces, welds::FAR_FACE)));
        let topo = y.topology();
        let across = (0..topo.edges.len() as u32)
            .find(|&e| welds::joins_the_sheets(topo.edges[e as usize]))
            .unwrap_or_else(|| panic!("no tube"));
        let tube = tube_across(&y, &topo, across).unwrap_or_else(|| panic!("no tube"));
        assert_eq!(tube.len(), 6);
        assert!(without_tubes(&y, &topo, &[tube]).is_none());
    }
}
