//! Where a vertex map reflects: its orientation read at the scale of a few
//! rings, and the parts read the other way mended.
//!
//! The true map of a pair keeps one orientation everywhere (or mirrors it
//! everywhere, which the measure accepts). fm's maps do not always: the
//! band-limited embeddings cannot tell a part from its mirror image, so a
//! leg may be read twisted, or a part welded to the other side mirrored
//! while the rest is not. A single face's turn ([`crate::mixed_orientation`])
//! is too noisy to find such parts, as a map folds a thin part's
//! cross-section without reflecting it; a ball of rings is not.
//!
//! Around each vertex `y` of Y, the ball `B` of its `rings` rings and the
//! images `t(B)` on X are compared as point sets that carry their normals:
//! `P = [p_i - mean(p); e n_Y(i)]`, `Q = [q_t(i) - mean(q); e n_X(t(i))]`,
//! with `e` the ball's radius. The orthogonal map that best carries `P`
//! onto `Q` (orthogonal Procrustes) is a rotation when the map keeps the
//! orientation there and a reflection when it turns it; its determinant is
//! the sign of `det(P^T Q)`. The normals make the test work on a flat
//! patch, whose points alone leave the third axis free. The ground truth's
//! own maps reflect nowhere (docs/results.md).
//!
//! Where the map reflects on more than a small share of Y, the minority's
//! vertices are sent to the mirror images of their images on X (the
//! null's mirror map) and the dense rounds run again. That mends a part
//! read the other way, but a twisted part (a leg read as its own mirror)
//! goes to the other side of the shape; the two are told apart by the
//! functional map's commutativity with the Laplacians, which an isometry
//! keeps: the mended map is kept only if its map commutes better, both
//! before and after the rounds, and it reflects on less than half the
//! area it did.

use crate::rounds::{MapAndC, Rounds};
use faer::Mat;
use mesh_core::geometry::{Vec3, sub};
use mesh_core::{MatchError, Topology, TriMesh};
use rayon::prelude::*;
use std::collections::VecDeque;

/// Y's side of the test, computed once per pair: Y's normals, the
/// vertices' shares of Y's area and the balls' size. The balls themselves
/// are walked as they are read, so that a 50k-vertex mesh's balls of 11
/// rings (about 400 vertices each) are never all held at once.
pub struct Balls<'a> {
    y: &'a TriMesh,
    topo_y: &'a Topology,
    normals_y: Vec<Vec3>,
    area_share: Vec<f64>,
    rings: usize,
    radius: f64,
}

/// Vertices whose balls one task walks with one scratch space.
const CHUNK: usize = 1024;

impl<'a> Balls<'a> {
    /// The balls of `rings` rings around every vertex of `y`.
    pub fn new(y: &'a TriMesh, topo_y: &'a Topology, rings: usize) -> Self {
        let h = mesh_core::mesh::mean_edge_length(y.positions(), &topo_y.edges);
        Self {
            y,
            topo_y,
            normals_y: y.vertex_normals(),
            area_share: y.vertex_area_shares(),
            rings,
            radius: rings as f64 * h,
        }
    }

    /// The ball of `v` into `ball`, breadth first; `depth` is all
    /// `usize::MAX` before and after.
    fn walk(&self, v: usize, depth: &mut [usize], queue: &mut VecDeque<u32>, ball: &mut Vec<u32>) {
        ball.clear();
        depth[v] = 0;
        queue.push_back(v as u32);
        while let Some(u) = queue.pop_front() {
            ball.push(u);
            let d = depth[u as usize];
            if d == self.rings {
                continue;
            }
            for &w in self.topo_y.vertex_neighbors.row(u as usize) {
                if depth[w as usize] == usize::MAX {
                    depth[w as usize] = d + 1;
                    queue.push_back(w);
                }
            }
        }
        for &u in ball.iter() {
            depth[u as usize] = usize::MAX;
        }
    }

    /// Each vertex of Y: does the map `t` reflect around it? `x` with its
    /// vertex normals `normals_x`; X is scaled to Y's size for the normals'
    /// weight.
    pub fn reflected(&self, x: &TriMesh, normals_x: &[Vec3], t: &[u32]) -> Vec<bool> {
        let n = self.y.n_vertices();
        // The normals' weight: the ball's radius, on X scaled by the
        // shapes' sizes.
        let scale = (x.area() / self.y.area().max(f64::MIN_POSITIVE)).sqrt();
        let weights = (self.radius, self.radius * scale);
        let mut out = vec![false; n];
        out.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(chunk, part)| {
                let mut depth = vec![usize::MAX; n];
                let (mut queue, mut ball) = (VecDeque::new(), Vec::new());
                for (i, r) in part.iter_mut().enumerate() {
                    self.walk(chunk * CHUNK + i, &mut depth, &mut queue, &mut ball);
                    *r = self.reflects(x, normals_x, t, &ball, weights);
                }
            });
        out
    }

    /// Whether `t` reflects on `ball`: the sign of `det(P^T Q)`, the
    /// normals weighted by `(ey, ex)` on Y and on X.
    fn reflects(
        &self,
        x: &TriMesh,
        normals_x: &[Vec3],
        t: &[u32],
        ball: &[u32],
        (ey, ex): (f64, f64),
    ) -> bool {
        let (py, px) = (self.y.positions(), x.positions());
        let mean = |pts: &mut dyn Iterator<Item = Vec3>| {
            let mut m = [0.0; 3];
            for p in pts {
                (0..3).for_each(|i| m[i] += p[i]);
            }
            m.map(|s| s / ball.len() as f64)
        };
        let my = mean(&mut ball.iter().map(|&u| py[u as usize]));
        let mx = mean(&mut ball.iter().map(|&u| px[t[u as usize] as usize]));
        // H = P^T Q over the points and the normals.
        let mut h = [[0.0; 3]; 3];
        for &u in ball {
            let image = t[u as usize] as usize;
            let (a, b) = (sub(py[u as usize], my), sub(px[image], mx));
            let (na, nb) = (self.normals_y[u as usize], normals_x[image]);
            for i in 0..3 {
                for j in 0..3 {
                    h[i][j] += a[i] * b[j] + ey * ex * na[i] * nb[j];
                }
            }
        }
        det3(&h) < 0.0
    }

    /// The share of Y's area where the map reads against the majority
    /// (0: one orientation throughout; at most 0.5), and which way the
    /// majority reads (`true`: reflected).
    pub fn minority(&self, reflected: &[bool]) -> (f64, bool) {
        let turned: f64 = reflected
            .iter()
            .zip(&self.area_share)
            .filter(|(r, _)| **r)
            .map(|(_, a)| a)
            .sum();
        (turned.min(1.0 - turned), turned > 0.5)
    }
}

/// The null's side of the mending and its settings.
pub struct Mending<'a> {
    /// The null.
    pub x: &'a TriMesh,
    /// Its vertex normals.
    pub normals_x: &'a [Vec3],
    /// Its mirror map.
    pub mirror: &'a [u32],
    /// Both shapes' eigenvalues, at least the pair's basis size.
    pub lambda_x: &'a [f64],
    /// See `lambda_x`.
    pub lambda_y: &'a [f64],
    /// Rings of the balls ([`rings_for`]).
    pub rings: usize,
    /// The share of Y's area above which a map is mended.
    pub above: f64,
    /// Most dense rounds after mending.
    pub dense_rounds: usize,
}

impl Mending<'_> {
    /// The map `t` (Y to X) with its reflected parts mended, and its `C`,
    /// when that is kept (see the module doc); the figures it went by
    /// pushed to `diagnostics`.
    pub fn mend(
        &self,
        y: &TriMesh,
        topo_y: &Topology,
        rounds: &Rounds<'_>,
        t: &[u32],
        diagnostics: &mut Vec<(&'static str, f64)>,
    ) -> Result<Option<MapAndC>, MatchError> {
        // No map reflects on more than half its area against the majority.
        if self.above >= 0.5 {
            return Ok(None);
        }
        let balls = Balls::new(y, topo_y, self.rings);
        let reflected = balls.reflected(self.x, self.normals_x, t);
        let (share, majority) = balls.minority(&reflected);
        diagnostics.push(("reflected", share));
        if share <= self.above {
            return Ok(None);
        }
        let size = rounds.size();
        let commuting = |c: &Mat<f64>| commutativity(c, self.lambda_x, self.lambda_y);
        let before = commuting(&rounds.pull_back(t, size));
        let sent = mirrored(&reflected, majority, t, self.mirror);
        let start = commuting(&rounds.pull_back(&sent, size));
        diagnostics.push(("commutativity", before));
        diagnostics.push(("commutativity_mirrored", start));
        if start >= before {
            return Ok(None);
        }
        let (mended, c) = rounds.settle(sent, self.dense_rounds)?;
        let after = balls
            .minority(&balls.reflected(self.x, self.normals_x, &mended))
            .0;
        let settled = commuting(&c);
        diagnostics.push(("reflected_mended", after));
        diagnostics.push(("commutativity_mended", settled));
        Ok((after < 0.5 * share && settled < before).then_some((mended, c)))
    }
}

/// `t` with the minority's vertices sent to the mirror images of their
/// images (`mirror`: the null's mirror map).
pub fn mirrored(reflected: &[bool], majority: bool, t: &[u32], mirror: &[u32]) -> Vec<u32> {
    t.iter()
        .zip(reflected)
        .map(|(&image, &r)| {
            if r == majority {
                image
            } else {
                mirror[image as usize]
            }
        })
        .collect()
}

/// The rings of the balls for a mesh of `n` vertices: `scale * sqrt(n)`,
/// at least 2, so that a ball covers the same share of the shape at every
/// resolution.
pub fn rings_for(n: usize, scale: f64) -> usize {
    ((scale * (n as f64).sqrt()).round() as usize).max(2)
}

/// How far the functional map `c` (X's coefficients to Y's, `k x k`) is
/// from commuting with the two Laplacians, relative to its size:
/// `|Lambda_Y C - C Lambda_X| / |C|`, each spectrum divided by its `k`-th
/// eigenvalue. An isometry's map commutes; a map with a part sent to the
/// wrong side commutes less well.
pub fn commutativity(c: &Mat<f64>, lambda_x: &[f64], lambda_y: &[f64]) -> f64 {
    let k = c.nrows();
    let (sx, sy) = (
        lambda_x[k - 1].max(f64::MIN_POSITIVE),
        lambda_y[k - 1].max(f64::MIN_POSITIVE),
    );
    let (mut off, mut norm) = (0.0, 0.0);
    for j in 0..k {
        for i in 0..k {
            let cij = c[(i, j)];
            off += ((lambda_y[i] / sy - lambda_x[j] / sx) * cij).powi(2);
            norm += cij * cij;
        }
    }
    (off / norm.max(f64::MIN_POSITIVE)).sqrt()
}

/// The determinant of a 3 x 3 matrix, row by row.
pub(crate) fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::unmix;
    use mesh_core::Shape;
    use mesh_core::shapes::icosphere;

    /// The unit sphere, its topology and its mirror map about x = 0.
    fn sphere() -> (TriMesh, Topology, Vec<u32>) {
        let s = icosphere(4, 1.0);
        let shape = Shape::new("sphere", s.clone());
        let mirror = unmix::mirror(&shape).unwrap().as_ref().clone().unwrap();
        let topo = s.topology();
        (s, topo, mirror)
    }

    #[test]
    fn the_identity_reflects_nowhere_and_the_mirror_everywhere() {
        let (s, topo, mirror) = sphere();
        let balls = Balls::new(&s, &topo, 3);
        let normals = s.vertex_normals();
        let identity: Vec<u32> = (0..s.n_vertices() as u32).collect();
        let kept = balls.reflected(&s, &normals, &identity);
        assert!(kept.iter().all(|r| !r));
        assert_eq!(balls.minority(&kept), (0.0, false));
        let turned = balls.reflected(&s, &normals, &mirror);
        assert!(turned.iter().all(|&r| r));
        let (share, majority) = balls.minority(&turned);
        assert!(share.abs() < 1e-12 && majority, "{share} {majority}");
    }

    #[test]
    fn a_part_read_the_other_way_is_found_and_sent_back() {
        let s = icosphere(5, 1.0);
        let shape = Shape::new("sphere", s.clone());
        let mirror = unmix::mirror(&shape).unwrap().as_ref().clone().unwrap();
        let topo = s.topology();
        let n = s.n_vertices();
        // The identity where x < 0.3, the mirror image elsewhere: a cap of
        // (1 - 0.3) / 2 = 35% of the area.
        let part: Vec<bool> = s.positions().iter().map(|p| p[0] >= 0.3).collect();
        let t: Vec<u32> = (0..n as u32)
            .map(|v| {
                if part[v as usize] {
                    mirror[v as usize]
                } else {
                    v
                }
            })
            .collect();
        let balls = Balls::new(&s, &topo, 3);
        let reflected = balls.reflected(&s, &s.vertex_normals(), &t);
        let (share, majority) = balls.minority(&reflected);
        assert!(
            (0.33..0.40).contains(&share) && !majority,
            "{share} {majority}"
        );
        // Away from the seam (where a ball holds both readings: 3 rings of
        // edges of about 0.04) the test finds the part on every vertex.
        let far: Vec<usize> = (0..n)
            .filter(|&v| (s.positions()[v][0] - 0.3).abs() > 0.15)
            .collect();
        let wrong = far.iter().filter(|&&v| reflected[v] != part[v]).count();
        assert_eq!(
            wrong,
            0,
            "{wrong} of {} vertices away from the seam",
            far.len()
        );
        let mended = mirrored(&reflected, majority, &t, &mirror);
        let home = mended
            .iter()
            .enumerate()
            .filter(|&(v, &w)| v as u32 == w)
            .count();
        assert!(home as f64 > 0.95 * n as f64, "{home} of {n}");
    }

    #[test]
    fn a_diagonal_map_commutes_and_one_across_the_spectrum_does_not() {
        let lambda = [0.0, 1.0, 2.0, 4.0];
        let identity = Mat::<f64>::identity(4, 4);
        assert_eq!(commutativity(&identity, &lambda, &lambda), 0.0);
        // The first and the last eigenfunction exchanged: |(1 - 0) * 1| on
        // two entries of a map of norm 2, so sqrt(2 / 4).
        let mut swapped = identity.clone();
        swapped[(0, 0)] = 0.0;
        swapped[(3, 3)] = 0.0;
        swapped[(0, 3)] = 1.0;
        swapped[(3, 0)] = 1.0;
        let c = commutativity(&swapped, &lambda, &lambda);
        assert!((c - 0.5f64.sqrt()).abs() < 1e-12, "{c}");
    }

    #[test]
    fn the_balls_cover_the_same_share_at_every_resolution() {
        assert_eq!(rings_for(4000, 0.05), 3);
        assert_eq!(rings_for(25290, 0.05), 8);
        assert_eq!(rings_for(52565, 0.05), 11);
        assert_eq!(rings_for(100, 0.05), 2);
    }
}
