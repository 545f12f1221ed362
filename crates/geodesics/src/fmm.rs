//! Fast marching on triangulated surfaces (Kimmel & Sethian 1998).
//!
//! The front grows from the sources in order of distance (a binary heap of
//! trial vertices). When a vertex `v` is accepted, each triangle `(v, u, c)` with
//! `c` not yet accepted updates `c`: if `u` is accepted too, from both known
//! values, else along the edge `vc`.
//!
//! The two-value update unfolds the triangle into the plane and treats the
//! front as coming from a virtual point source `S` with `|S A| = T_A` and
//! `|S B| = T_B`, on the far side of the edge `AB` from `C`; then
//! `T_C = |S C|` when the segment `S C` crosses the edge `AB` inside the
//! triangle. This is exact on flat meshes for a point source and first-order
//! accurate on curved ones. Where the segment passes outside `AB` (the front
//! arrives from outside the triangle, as it does at obtuse angles) the update
//! falls back to the edge values `T_A + |AC|`, `T_B + |BC|`, and then, as
//! Kimmel and Sethian do for obtuse triangles, the triangle is unfolded across
//! the edge opposite `C` to find an accepted vertex `D` inside the angle at `C`,
//! which gives the two virtual triangles `(C; A, D)` and `(C; D, B)`.
//!
//! Cost per source: `O(V log V)`; setup: the per-face edge lengths and layouts,
//! copied into one record per (vertex, face) incidence so that accepting a
//! vertex reads one contiguous block.
//!
//! Time per source on TOSCA david0 (52,565 vertices), measured along the way
//! with a loop of 50 sources in one sitting: face records read through the
//! vertex-face table 17.7 ms; incidence records 16.3 ms; reading the next
//! vertex's first incidence while updating the current one's neighbours (its
//! cache miss then overlaps the updates) 15.4 ms; one branch on the two other
//! corners' states per incidence instead of a loop over them 13.5 ms. Tried and
//! not kept: Floyd's bottom-up sift-down, reading ahead the heap's three
//! smallest (15.8 ms) and three lines of the next block (16.2 ms), a Morton
//! renumbering of the vertices (david0's own order is already as good).

use crate::dijkstra::{Entry, check_output, seed_front};
use crate::source::Source;
use crate::work::FieldWork;
use mesh_core::{FaceId, Result, Topology, TriMesh, geometry};

/// One face seen from one of its corners `v`: what accepting `v` reads to
/// update the face's two other corners, stored with `v`'s other incidences so
/// that accepting a vertex reads one contiguous block (reading the face records
/// instead, one cache miss each, was most of the time per source). Local
/// corners: 0 is `v`, 1 and 2 follow it in the face's order.
/// 64 bytes, one cache line (the face it comes from is kept apart, in
/// [`FastMarching::vf_face`], for the rare obtuse unfolding).
#[derive(Clone, Copy, Debug)]
#[repr(align(64))]
struct Incidence {
    /// The vertices at local corners 1 and 2.
    other: [u32; 2],
    /// `len[k]`: length of the edge opposite local corner `k`.
    len: [f64; 3],
    /// `xy[k - 1]`: local corner `k` (1 or 2) laid in the plane with the opposite
    /// edge on the x axis (`A = (0, 0)` at corner `k + 1`, `B = (|AB|, 0)` at
    /// corner `k + 2`), `y >= 0`.
    xy: [[f64; 2]; 2],
}

/// Fast marching on one mesh.
#[derive(Clone, Debug)]
pub struct FastMarching {
    /// Per face, `len[k]`: length of the edge opposite corner `k` (read by the
    /// obtuse unfolding; the incidences hold their own copies).
    len: Vec<[f64; 3]>,
    vf_off: Vec<u32>,
    /// The faces around each vertex (`vf_off[v]..vf_off[v + 1]`).
    vf: Vec<Incidence>,
    /// The face of each incidence, and the vertex's corner in it
    /// (`face << 2 | corner`).
    vf_face: Vec<u32>,
    /// Face across the edge opposite corner `k` (`u32::MAX` if none).
    across: Vec<[u32; 3]>,
    mesh: TriMesh,
}

impl FastMarching {
    /// Prepare `mesh`.
    pub fn new(mesh: &TriMesh, topo: &Topology) -> Self {
        let faces = mesh.faces();
        let len: Vec<[f64; 3]> = (0..faces.len())
            .map(|f| {
                let c = mesh.face_corners(f);
                [
                    geometry::dist(c[1], c[2]),
                    geometry::dist(c[2], c[0]),
                    geometry::dist(c[0], c[1]),
                ]
            })
            .collect();
        // Edge k of a face (corners k, k+1) is opposite corner k+2.
        let across = (0..faces.len())
            .map(|f| {
                let mut a = [u32::MAX; 3];
                for k in 0..3 {
                    if let Some(g) = topo.face_neighbor(FaceId(f as u32), k) {
                        a[(k + 2) % 3] = g.0;
                    }
                }
                a
            })
            .collect();
        let vf: Vec<u32> = (0..mesh.n_vertices())
            .flat_map(|v| {
                let faces = &faces;
                topo.vertex_faces.row(v).iter().map(move |&f| {
                    let k = (0..3)
                        .position(|k| faces[f as usize][k] as usize == v)
                        .unwrap_or(0);
                    (f << 2) | k as u32
                })
            })
            .collect();
        let layout: Vec<[[f64; 2]; 3]> = len
            .iter()
            .map(|l: &[f64; 3]| {
                let mut out = [[0.0; 2]; 3];
                for kc in 0..3 {
                    let (ab, ac, bc) = (l[kc], l[(kc + 2) % 3], l[(kc + 1) % 3]);
                    let cx = if ab > 0.0 {
                        (ac * ac - bc * bc + ab * ab) / (2.0 * ab)
                    } else {
                        0.0
                    };
                    out[kc] = [cx, (ac * ac - cx * cx).max(0.0).sqrt()];
                }
                out
            })
            .collect();
        let incidences = vf
            .iter()
            .map(|&fk| {
                let (f, kv) = ((fk >> 2) as usize, (fk & 3) as usize);
                let (t, l, xy) = (&faces[f], &len[f], &layout[f]);
                let g = |k: usize| (kv + k) % 3;
                Incidence {
                    other: [t[g(1)], t[g(2)]],
                    len: [l[g(0)], l[g(1)], l[g(2)]],
                    xy: [xy[g(1)], xy[g(2)]],
                }
            })
            .collect();
        Self {
            len,
            vf_off: topo.vertex_faces.offsets().to_vec(),
            vf: incidences,
            vf_face: vf,
            across,
            mesh: mesh.clone(),
        }
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.vf_off.len() - 1
    }

    /// Fast-marching distances from the nearest of `sources`, infinite where
    /// unreachable, until every vertex of `targets` (all vertices if empty)
    /// is accepted; the others are then set to infinity, so every finite
    /// value is final.
    pub fn distances_until(
        &self,
        sources: &[Source],
        out: &mut [f64],
        targets: &[u32],
    ) -> Result<()> {
        let n = self.n_vertices();
        check_output(out, n)?;
        let mut work = FieldWork::new(n);
        self.field_until(sources, targets, &mut work)?;
        out.copy_from_slice(work.row());
        Ok(())
    }

    /// [`FastMarching::distances_until`] into `work`, reused from the
    /// previous field: the cost is that of the vertices the front reaches,
    /// however large the mesh.
    pub fn field_until(
        &self,
        sources: &[Source],
        targets: &[u32],
        work: &mut FieldWork,
    ) -> Result<()> {
        let n = self.n_vertices();
        work.reset(n);
        let FieldWork {
            row: out,
            alive,
            heap,
            is_target,
            written,
            settled,
        } = work;
        let seeds = seed_front(&self.mesh, sources, out, |v| written.push(v))?;
        let mut pending = crate::Pending::reuse(std::mem::take(is_target), n, targets)?;
        for Entry(d, v) in seeds.into_vec() {
            heap.push_or_decrease(d, v);
        }
        let mut touched = 0u32;
        while let Some((_, v)) = heap.pop() {
            let vu = v as usize;
            if alive[vu] {
                continue;
            }
            alive[vu] = true;
            settled.push(v);
            if pending.reached(v) {
                // Only final values stay finite.
                for &w in written.iter() {
                    if !alive[w as usize] {
                        out[w as usize] = f64::INFINITY;
                    }
                }
                break;
            }
            // Read the incidences of the vertex likely to be accepted next, so
            // that their cache misses overlap this vertex's updates.
            if let Some(w) = heap.peek() {
                let (i, j) = (
                    self.vf_off[w as usize] as usize,
                    self.vf_off[w as usize + 1] as usize,
                );
                if i < j {
                    touched = touched.wrapping_add(self.vf[i].other[0]);
                }
            }
            for i in self.vf_off[vu] as usize..self.vf_off[vu + 1] as usize {
                let inc = &self.vf[i];
                let [c1, c2] = inc.other.map(|c| c as usize);
                // The edge v c_k is opposite local corner 3 - k.
                let (cand, c) = match (alive[c1], alive[c2]) {
                    (true, true) => continue,
                    (false, false) => {
                        let d = out[vu] + inc.len[1];
                        if d < out[c2] {
                            if out[c2] == f64::INFINITY {
                                written.push(c2 as u32);
                            }
                            out[c2] = d;
                            heap.push_or_decrease(d, c2 as u32);
                        }
                        (out[vu] + inc.len[2], c1)
                    }
                    (false, true) => (self.update(i, vu, 1, out), c1),
                    (true, false) => (self.update(i, vu, 2, out), c2),
                };
                if cand < out[c] {
                    if out[c] == f64::INFINITY {
                        written.push(c as u32);
                    }
                    out[c] = cand;
                    heap.push_or_decrease(cand, c as u32);
                }
            }
        }
        std::hint::black_box(touched);
        *is_target = pending.recycle(targets);
        Ok(())
    }

    /// The value at local corner `kc` (1 or 2) of incidence `i`, of accepted
    /// vertex `v`, from its two other (accepted) corners.
    #[inline]
    fn update(&self, i: usize, v: usize, kc: usize, t: &[f64]) -> f64 {
        let inc = &self.vf[i];
        let vertex = |k: usize| if k == 0 { v } else { inc.other[k - 1] as usize };
        let (ka, kb) = ((kc + 1) % 3, (kc + 2) % 3);
        let (a, b) = (vertex(ka), vertex(kb));
        let l = inc.len;
        // |AB| = len opposite C, |AC| = len opposite B, |BC| = len opposite A.
        let (ab, ac, bc) = (l[kc], l[kb], l[ka]);
        let edge = (t[a] + ac).min(t[b] + bc);
        // C in the plane with A = (0, 0), B = (ab, 0), C above the axis.
        let [cx, cy] = inc.xy[kc - 1];
        match point_source(t[a], t[b], ab, cx, cy) {
            Some(v) => v.min(edge),
            // Obtuse at C: the front may come through the far side of AB, and
            // unfolding across AB finds it. At an acute C the edge values stand.
            None if ab * ab > ac * ac + bc * bc => {
                let fk = self.vf_face[i];
                let (f, kv) = ((fk >> 2) as usize, (fk & 3) as usize);
                match self.unfolded(f, (kv + kc) % 3, cx, cy, t) {
                    Some(v) => v.min(edge),
                    None => edge,
                }
            }
            None => edge,
        }
    }

    /// Kimmel-Sethian unfolding: the face across the edge AB opposite C, laid in
    /// C's plane; if its far vertex D is accepted and lies inside the angle at C,
    /// the virtual triangles (C; A, D) and (C; D, B) update C.
    fn unfolded(&self, f: usize, kc: usize, cx: f64, cy: f64, t: &[f64]) -> Option<f64> {
        let g = self.across[f][kc];
        if g == u32::MAX {
            return None;
        }
        let faces = self.mesh.faces();
        let tri = faces[f];
        let (a, b) = (tri[(kc + 1) % 3], tri[(kc + 2) % 3]);
        let tg = faces[g as usize];
        let kd = (0..3).find(|&k| tg[k] != a && tg[k] != b)?;
        let d = tg[kd] as usize;
        if !t[d].is_finite() {
            return None;
        }
        let lg = self.len[g as usize];
        let ka_g = (0..3).find(|&k| tg[k] == a)?;
        let kb_g = (0..3).find(|&k| tg[k] == b)?;
        let ab = lg[kd];
        let ad = lg[kb_g];
        let bd = lg[ka_g];
        // D below the axis AB (the far side from C).
        let dx = (ad * ad - bd * bd + ab * ab) / (2.0 * ab);
        let dy = -(ad * ad - dx * dx).max(0.0).sqrt();
        // D must lie inside the angle ACB, seen from C.
        let cross = |ux: f64, uy: f64, vx: f64, vy: f64| ux * vy - uy * vx;
        let (cax, cay) = (-cx, -cy);
        let (cbx, cby) = (ab - cx, -cy);
        let (cdx, cdy) = (dx - cx, dy - cy);
        if cross(cax, cay, cdx, cdy) * cross(cax, cay, cbx, cby) < 0.0
            || cross(cbx, cby, cdx, cdy) * cross(cbx, cby, cax, cay) < 0.0
        {
            return None;
        }
        let cd = (cdx * cdx + cdy * cdy).sqrt();
        let mut best = t[d] + cd;
        // Virtual triangles (C; A, D) and (C; D, B), each laid with its first
        // known vertex at the origin and the second on the positive x axis.
        for (p, q, tp, tq) in [
            ((0.0, 0.0), (dx, dy), t[a as usize], t[d]),
            ((dx, dy), (ab, 0.0), t[d], t[b as usize]),
        ] {
            let (ex, ey) = (q.0 - p.0, q.1 - p.1);
            let e = (ex * ex + ey * ey).sqrt();
            if e <= 0.0 {
                continue;
            }
            let (ux, uy) = (ex / e, ey / e);
            let (rx, ry) = (cx - p.0, cy - p.1);
            let lx = rx * ux + ry * uy;
            let ly = (-rx * uy + ry * ux).abs();
            if let Some(v) = point_source(tp, tq, e, lx, ly) {
                best = best.min(v);
            }
        }
        Some(best)
    }
}

/// `T_C` from a virtual point source `S` with `|S A| = ta`, `|S B| = tb`, for
/// `A = (0, 0)`, `B = (ab, 0)`, `C = (cx, cy)` with `cy >= 0` and `S` below the
/// axis; `None` when no such source exists or the segment `S C` misses `AB`.
fn point_source(ta: f64, tb: f64, ab: f64, cx: f64, cy: f64) -> Option<f64> {
    if ab <= 0.0 {
        return None;
    }
    let sx = (ta * ta - tb * tb + ab * ab) / (2.0 * ab);
    let sy2 = ta * ta - sx * sx;
    if sy2 < 0.0 {
        return None;
    }
    let sy = -sy2.sqrt();
    let dy = cy - sy;
    if dy <= 0.0 {
        return None;
    }
    // Where the segment S C crosses the axis.
    let x = sx + (cx - sx) * (-sy) / dy;
    if x < 0.0 || x > ab {
        return None;
    }
    Some(((cx - sx) * (cx - sx) + dy * dy).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_source_is_exact_in_the_plane() {
        // Source at (0.3, -2); A = (0,0), B = (1,0), C = (0.4, 0.8).
        let s = (0.3f64, -2.0f64);
        let d = |x: f64, y: f64| ((x - s.0).powi(2) + (y - s.1).powi(2)).sqrt();
        let got = point_source(d(0.0, 0.0), d(1.0, 0.0), 1.0, 0.4, 0.8).unwrap();
        assert!((got - d(0.4, 0.8)).abs() < 1e-12);
        // A source whose ray to C misses AB.
        let s2 = (-3.0f64, -0.1f64);
        let d2 = |x: f64, y: f64| ((x - s2.0).powi(2) + (y - s2.1).powi(2)).sqrt();
        assert!(point_source(d2(0.0, 0.0), d2(1.0, 0.0), 1.0, 0.9, 0.5).is_none());
    }
}
