//! A map that mixes the two orientations, mended with the null's mirror
//! symmetry.
//!
//! Where a change of topology joins the two sides of a shape (a weld from
//! one thigh to the other) or spikes cut it up, the dense rounds can send
//! a part of Y to the mirror image of its place on X while the rest keeps
//! the direct reading: the measure accepts either reading, but not both in
//! one map. Each face of Y turns, through the map, one way or the other
//! against X's normals ([`mixed_orientation`]); the faces turning
//! against the majority, smoothed over the vertex rings so that a single
//! face turned by the map's jitter does not count, mark the parts read the
//! other way, and their vertices go to the mirror images of their images:
//! `t'(y) = S(t(y))` with `S` the null's mirror map
//! ([`mesh_core::symmetry::mirror_map`]).

use mesh_core::geometry::{Vec3, cross, dot, sub};
use mesh_core::symmetry::mirror_map;
use mesh_core::{CacheKey, MatchError, Shape, Topology, TriMesh};
use std::sync::Arc;

/// A mended map is kept only if fewer of its faces than this turn against
/// the majority, as in a map that keeps one reading (on the default
/// dataset those stay under 0.08, most under 0.05). Mended maps that only
/// came down to 0.13-0.15 (shot noise on the biped: spikes, not a mirrored
/// part, turn those faces) were worse than before (docs/results.md).
pub const ACCEPT_BELOW: f64 = 0.05;

/// Rounds of averaging over the vertex rings that decide the parts.
pub const ROUNDS: usize = 10;

/// The fraction of Y's faces that a vertex map `t` (Y to X) sends to the
/// orientation of the minority: each face's images, seen against X's
/// normal at the first, turn one way or the other; a map that keeps or
/// mirrors the orientation throughout gives 0, one that mixes both up to
/// 0.5. Faces whose images coincide are left out.
pub fn mixed_orientation(x: &TriMesh, normals: &[Vec3], y: &TriMesh, t: &[u32]) -> f64 {
    let (pos, neg) = turn_counts(&face_turns(x, normals, y, t));
    pos.min(neg) as f64 / (pos + neg).max(1) as f64
}

/// The faces turning each way among `turns` ([`face_turns`]): `(+1, -1)`.
pub(crate) fn turn_counts(turns: &[f64]) -> (usize, usize) {
    let pos = turns.iter().filter(|&&s| s > 0.0).count();
    let neg = turns.iter().filter(|&&s| s < 0.0).count();
    (pos, neg)
}

/// Fewest vertices of the null in two-cycles or fixed points of its mirror
/// map for the map to be used (as the dataset's symmetry files ask).
const MIN_INVOLUTION: f64 = 0.9;

/// The cache key of a null's mirror map.
#[derive(Debug, Hash, PartialEq, Eq)]
struct MirrorKey;

impl CacheKey for MirrorKey {
    /// `None` when the shape has no mirror plane among the coordinate planes.
    type Value = Option<Vec<u32>>;
}

/// The mirror map of `shape` about the coordinate plane it is most
/// symmetric about, if it is symmetric enough; computed once per shape.
pub fn mirror(shape: &Shape) -> Result<Arc<Option<Vec<u32>>>, MatchError> {
    shape.cached(MirrorKey, |_| {
        Ok(mirror_map(shape.mesh(), None, MIN_INVOLUTION)
            .ok()
            .map(|m| m.map))
    })
}

/// Each face of `y` through `t`: +1 or -1 by the way its images turn
/// against X's normal at the first, 0 when two images coincide or the
/// turn is flat.
pub(crate) fn face_turns(x: &TriMesh, normals: &[Vec3], y: &TriMesh, t: &[u32]) -> Vec<f64> {
    y.faces()
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| t[v as usize]);
            if a == b || b == c || a == c {
                return 0.0;
            }
            let [pa, pb, pc] = [a, b, c].map(|v| x.positions()[v as usize]);
            let turn = dot(normals[a as usize], cross(sub(pb, pa), sub(pc, pa)));
            // Not `signum`, which makes +1 of a flat (zero) turn.
            if turn > 0.0 {
                1.0
            } else if turn < 0.0 {
                -1.0
            } else {
                0.0
            }
        })
        .collect()
}

/// `t` with the vertices of the parts read against the majority
/// orientation sent to the mirror images of their images; `rounds` of
/// averaging over the vertex rings decide what a part is.
pub fn unmixed(
    x: &TriMesh,
    normals: &[Vec3],
    y: &TriMesh,
    topo_y: &Topology,
    t: &[u32],
    mirror: &[u32],
    rounds: usize,
) -> Vec<u32> {
    let turns = face_turns(x, normals, y, t);
    let majority = turns.iter().sum::<f64>().signum();
    let n = y.n_vertices();
    // Per vertex, the mean turn of its faces, positive for the majority's.
    let mut score = vec![0.0; n];
    let mut count = vec![0.0f64; n];
    for (f, &s) in y.faces().iter().zip(&turns) {
        for &v in f {
            score[v as usize] += s * majority;
            count[v as usize] += 1.0;
        }
    }
    for (s, c) in score.iter_mut().zip(&count) {
        *s /= c.max(1.0);
    }
    let mut next = score.clone();
    for _ in 0..rounds {
        for (v, out) in next.iter_mut().enumerate() {
            let ring = topo_y.vertex_neighbors.row(v);
            let sum: f64 = ring.iter().map(|&u| score[u as usize]).sum::<f64>() + score[v];
            *out = sum / (ring.len() + 1) as f64;
        }
        std::mem::swap(&mut score, &mut next);
    }
    t.iter()
        .zip(&score)
        .map(|(&image, &s)| {
            if s < 0.0 {
                mirror[image as usize]
            } else {
                image
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes::icosphere;

    #[test]
    fn a_half_read_the_other_way_is_mended() {
        // The sphere is symmetric about x = 0; map it to itself, the
        // identity on one half (x < 0.3) and the mirror image on the rest.
        let s = icosphere(4, 1.0);
        let shape = Shape::new("sphere", s.clone());
        let m = mirror(&shape).unwrap();
        let m = m.as_ref().as_ref().unwrap();
        let t: Vec<u32> = (0..s.n_vertices() as u32)
            .map(|v| {
                if s.positions()[v as usize][0] < 0.3 {
                    v
                } else {
                    m[v as usize]
                }
            })
            .collect();
        let normals = s.vertex_normals();
        let topo = s.topology();
        let before = mixed_orientation(&s, &normals, &s, &t);
        assert!(before > 0.2, "the test map should be mixed: {before}");
        let mended = unmixed(&s, &normals, &s, &topo, &t, m, 10);
        let after = mixed_orientation(&s, &normals, &s, &mended);
        assert!(after < 0.02, "still mixed: {after}");
        // Nearly every vertex back on itself (the seam may stay mirrored).
        let home = mended
            .iter()
            .enumerate()
            .filter(|&(v, &w)| v as u32 == w)
            .count();
        assert!(home as f64 > 0.95 * s.n_vertices() as f64, "{home}");
    }
}
