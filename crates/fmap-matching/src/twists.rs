//! Twisted parts: where the map turns faces of Y against the orientation
//! the rest of it keeps, each such part is placed again by the best rigid
//! motion of the right handedness.
//!
//! A thin part (a leg, an arm, a tail) is a tube whose circumference the
//! basis does not resolve: the dense rounds send it to the right part of X
//! but may read its cross-section mirrored, and the faces there turn
//! against the majority ([`crate::mixed_orientation`]). The vertices of the
//! turned faces, in connected parts `P`, and the [`RINGS`] rings around
//! each (whose images are right) are read as follows. The rings give the
//! motion: `R` and the centroids `c_Y, c_X` minimizing
//! `sum_v |s R (y_v - c_Y) - (x_t(v) - c_X)|^2` over the rings' vertices,
//! `R` orthogonal with `det R` the majority's handedness (orthogonal
//! Procrustes, the smallest singular direction turned when needed: a ring
//! around a tube is nearly flat, and only the handedness tells the turned
//! reading from the right one), `s = sqrt(A_X / A_Y)` the ratio of the
//! areas. Where the motion fits the rings within [`RING_FIT`] mean edges
//! of X (a rigid region, not one that bends) and fits the part
//! [`PART_RATIO`] times worse than the rings (the part is what turned),
//! each vertex of `P` goes to the vertex of X nearest
//! `s R (y_v - c_Y) + c_X`. Parts above [`MAX_PART_SHARE`] of Y are left
//! alone. [`PASSES`] passes, each kept only if fewer faces then turn.
//!
//! Cost per pass: `O(F)` for the turns, `O(|P| log N)` for the nearest
//! vertices.

use faer::Mat;
use mesh_core::geometry::{Vec3, sub};
use mesh_core::knn::NearestNeighbors;
use mesh_core::{Cancel, MatchError, Topology, TriMesh};

/// Rings around a turned part whose images join the fit.
pub const RINGS: usize = 2;

/// Passes of re-placing; each finds the parts again.
pub const PASSES: usize = 3;

/// The largest root-mean-square distance, in X's mean edges, between the
/// moved rings and their images for a part to move: beyond it the region
/// bends rather than turns (chosen on the real dog's pose 1, whose turned
/// parts lie on its bending back, and the default dataset).
pub const RING_FIT: f64 = 2.0;

/// How much worse the part's images must fit the rings' motion than the
/// rings do for the part to move: a twisted part disagrees with the motion
/// its rings follow, a bent one does not.
pub const PART_RATIO: f64 = 1.5;

/// The largest part placed again, as a share of Y's vertices: a twist is
/// a thin part's (the zoo's largest 7%, the default dataset's 3%); a map
/// that reads a third of Y the other way (0.39 on the biped's shot noise
/// 4) is no rigid part, and the unmixing stage is what answers it.
pub const MAX_PART_SHARE: f64 = 0.1;

/// The pair as the re-placing reads it.
pub struct Twists<'a> {
    /// The null.
    pub x: &'a TriMesh,
    /// X's vertex normals.
    pub normals_x: &'a [Vec3],
    /// The target.
    pub y: &'a TriMesh,
    /// Y's topology (its vertex rings).
    pub topo_y: &'a Topology,
    /// `sqrt(A_X / A_Y)`.
    pub scale: f64,
    /// X's mean edge length.
    pub edge_x: f64,
}

impl Twists<'_> {
    /// `t` with its twisted parts placed again ([`PASSES`] passes, each
    /// kept if it turns fewer faces), and the passes kept; stopped with
    /// [`MatchError::Stopped`] before a pass once `cancel` says so.
    pub fn untwisted(&self, t: &[u32], cancel: &Cancel) -> Result<(Vec<u32>, usize), MatchError> {
        let nearest = NearestNeighbors::from_points3(self.x.positions());
        let mut map = t.to_vec();
        let mut turns = self.turns(&map);
        let mut turned = against_majority(&turns).1;
        let mut kept = 0;
        for _ in 0..PASSES {
            if turned == 0 {
                break;
            }
            cancel.check()?;
            let next = self.pass(&map, &turns, &nearest);
            let next_turns = self.turns(&next);
            let now = against_majority(&next_turns).1;
            if now >= turned {
                break;
            }
            (map, turns, turned, kept) = (next, next_turns, now, kept + 1);
        }
        Ok((map, kept))
    }

    /// How each face of Y turns through `t` ([`crate::unmix::face_turns`]).
    fn turns(&self, t: &[u32]) -> Vec<f64> {
        crate::unmix::face_turns(self.x, self.normals_x, self.y, t)
    }

    /// One pass over the map `t`, whose faces turn as `turns`: every turned
    /// part placed again.
    fn pass(&self, t: &[u32], turns: &[f64], nearest: &NearestNeighbors) -> Vec<u32> {
        let majority = against_majority(turns).0;
        let n = self.y.n_vertices();
        let mut in_turned = vec![false; n];
        for (f, &s) in self.y.faces().iter().zip(turns) {
            if s == -majority {
                for &v in f {
                    in_turned[v as usize] = true;
                }
            }
        }
        let rings = &self.topo_y.vertex_neighbors;
        let mut out = t.to_vec();
        let mut seen = vec![false; n];
        let mut depth = vec![usize::MAX; n];
        for start in 0..n {
            if !in_turned[start] || seen[start] {
                continue;
            }
            // The connected part of turned vertices from `start`.
            let mut part = vec![start as u32];
            seen[start] = true;
            let mut i = 0;
            while i < part.len() {
                for &w in rings.row(part[i] as usize) {
                    if in_turned[w as usize] && !seen[w as usize] {
                        seen[w as usize] = true;
                        part.push(w);
                    }
                }
                i += 1;
            }
            if part.len() < 3 || part.len() as f64 > MAX_PART_SHARE * n as f64 {
                continue;
            }
            // The part and its rings: the region of the fit.
            let mut region = part.clone();
            for &v in &part {
                depth[v as usize] = 0;
            }
            let mut i = 0;
            while i < region.len() {
                let v = region[i] as usize;
                if depth[v] < RINGS {
                    for &w in rings.row(v) {
                        if depth[w as usize] == usize::MAX {
                            depth[w as usize] = depth[v] + 1;
                            region.push(w);
                        }
                    }
                }
                i += 1;
            }
            let rings_of_part: Vec<u32> = region
                .iter()
                .copied()
                .filter(|&v| depth[v as usize] > 0)
                .collect();
            for &v in &region {
                depth[v as usize] = usize::MAX;
            }
            if rings_of_part.len() < 3 {
                continue;
            }
            let motion = self.fit(&rings_of_part, t, majority);
            let Some(motion) = motion else {
                continue;
            };
            // The motion must explain the rings (a rigid region) and the
            // part must disagree with it (a twist, not a bend).
            let (ring_fit, part_fit) = (
                motion.misfit(&rings_of_part, t, self),
                motion.misfit(&part, t, self),
            );
            if ring_fit > RING_FIT * self.edge_x || part_fit < PART_RATIO * ring_fit {
                continue;
            }
            for &v in &part {
                let q = motion.apply(self.y.positions()[v as usize]);
                if let Some((u, _)) = nearest.nearest(&q) {
                    out[v as usize] = u;
                }
            }
        }
        out
    }

    /// The rigid motion of handedness `sign` carrying the vertices
    /// `region` of Y onto their images, scaled by `scale`; `None` if the
    /// SVD fails.
    fn fit(&self, region: &[u32], t: &[u32], sign: f64) -> Option<Motion> {
        let (py, px) = (self.y.positions(), self.x.positions());
        let centroid = |points: &mut dyn Iterator<Item = Vec3>| {
            let (mut c, mut k) = ([0.0; 3], 0.0);
            for p in points {
                for a in 0..3 {
                    c[a] += p[a];
                }
                k += 1.0;
            }
            c.map(|s| s / k)
        };
        let cy = centroid(&mut region.iter().map(|&v| py[v as usize]));
        let cx = centroid(&mut region.iter().map(|&v| px[t[v as usize] as usize]));
        // H = sum (x - c_X)(y - c_Y)^T; R = U diag(1, 1, d) V^T.
        let mut h = Mat::<f64>::zeros(3, 3);
        for &v in region {
            let (a, b) = (sub(px[t[v as usize] as usize], cx), sub(py[v as usize], cy));
            for i in 0..3 {
                for j in 0..3 {
                    h[(i, j)] += a[i] * b[j];
                }
            }
        }
        let svd = h.svd().ok()?;
        let (u, w) = (svd.U(), svd.V());
        let uv: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..3).map(|l| u[(i, l)] * w[(j, l)]).sum())
        });
        let det_uv = crate::reflections::det3(&uv);
        let last = if det_uv * sign < 0.0 { -1.0 } else { 1.0 };
        let r = Mat::from_fn(3, 3, |i, j| {
            (0..3)
                .map(|l| u[(i, l)] * w[(j, l)] * if l == 2 { last } else { 1.0 })
                .sum::<f64>()
        });
        Some(Motion {
            r,
            cy,
            cx,
            scale: self.scale,
        })
    }
}

/// `x = s R (y - c_Y) + c_X`.
struct Motion {
    r: Mat<f64>,
    cy: Vec3,
    cx: Vec3,
    scale: f64,
}

impl Motion {
    /// The root-mean-square distance between the moved vertices `vs` of Y
    /// and their images under `t`.
    fn misfit(&self, vs: &[u32], t: &[u32], pair: &Twists<'_>) -> f64 {
        let (py, px) = (pair.y.positions(), pair.x.positions());
        let sum: f64 = vs
            .iter()
            .map(|&v| {
                let (q, x) = (self.apply(py[v as usize]), px[t[v as usize] as usize]);
                (0..3).map(|a| (q[a] - x[a]).powi(2)).sum::<f64>()
            })
            .sum();
        (sum / vs.len().max(1) as f64).sqrt()
    }

    fn apply(&self, p: Vec3) -> [f64; 3] {
        let d = sub(p, self.cy);
        let mut q = self.cx;
        for (i, qi) in q.iter_mut().enumerate() {
            *qi += self.scale * (0..3).map(|j| self.r[(i, j)] * d[j]).sum::<f64>();
        }
        q
    }
}

/// The majority's sign (+1 or -1) among the face turns `turns`, and the
/// faces turning against it.
fn against_majority(turns: &[f64]) -> (f64, usize) {
    let (pos, neg) = crate::unmix::turn_counts(turns);
    if pos >= neg { (1.0, neg) } else { (-1.0, pos) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::{shapes, symmetry};

    #[test]
    fn a_cap_read_mirrored_is_placed_back_and_a_clean_map_is_left_alone() {
        // The icosphere is its own mirror image under x -> -x; the map
        // reads the cap z > 0.88 mirrored and the rest as it is.
        let mesh = shapes::icosphere(3, 1.0);
        let topo = mesh.topology();
        let normals = mesh.vertex_normals();
        let mirror = symmetry::mirror_map(&mesh, Some(symmetry::Axis::X), 1.0)
            .unwrap_or_else(|e| panic!("{e}"))
            .map;
        let p = mesh.positions();
        let identity: Vec<u32> = (0..p.len() as u32).collect();
        let twisted: Vec<u32> = (0..p.len())
            .map(|v| if p[v][2] > 0.88 { mirror[v] } else { v as u32 })
            .collect();
        let twists = Twists {
            x: &mesh,
            normals_x: &normals,
            y: &mesh,
            topo_y: &topo,
            scale: 1.0,
            edge_x: mesh_core::mesh::mean_edge_length(mesh.positions(), &topo.edges),
        };
        assert!(against_majority(&twists.turns(&twisted)).1 > 20);
        let never = Cancel::never();
        let (mended, kept) = twists
            .untwisted(&twisted, &never)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(kept >= 1);
        assert_eq!(against_majority(&twists.turns(&mended)).1, 0);
        let wrong = mended.iter().zip(&identity).filter(|(a, b)| a != b).count();
        assert_eq!(wrong, 0, "{wrong} vertices off");
        assert_eq!(
            twists.untwisted(&identity, &never).ok(),
            Some((identity.clone(), 0))
        );
        // The mirror map turns every face alike: nothing to mend.
        assert_eq!(twists.untwisted(&mirror, &never).map(|r| r.1).ok(), Some(0));
        // A cap of a fifth of the sphere is no thin part: left alone.
        let large: Vec<u32> = (0..p.len())
            .map(|v| if p[v][2] > 0.6 { mirror[v] } else { v as u32 })
            .collect();
        assert!(against_majority(&twists.turns(&large)).1 > 100);
        assert_eq!(
            twists.untwisted(&large, &never).ok(),
            Some((large.clone(), 0))
        );
    }
}
