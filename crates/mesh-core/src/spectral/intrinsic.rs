//! The intrinsic Delaunay triangulation of a mesh (Bobenko & Springborn 2007;
//! Fisher, Springborn, Bobenko & Schroeder 2006) and its cotangent Laplacian.
//!
//! The triangulation keeps the mesh's vertices and metric (edge lengths) but
//! flips edges intrinsically until every interior edge is Delaunay: the two
//! angles opposite it sum to at most pi, i.e. `cot alpha + cot beta >= 0`. Its
//! cotangent Laplacian then has non-negative edge weights (an M-matrix), which
//! makes diffusion-based methods such as the heat method accurate on meshes with
//! obtuse triangles. A flip replaces the diagonal of the quad formed by two
//! triangles with the other diagonal, whose length follows from laying the two
//! triangles out in the plane. Before flipping, all lengths are mollified
//! (Sharp & Crane 2020): a small constant is added to every edge so that each
//! triangle satisfies the triangle inequality with a margin of `1e-6` of the
//! mean edge length, which keeps nearly degenerate faces away from zero area.
//!
//! Cost: `O(F)` plus the flips (in practice a small multiple of the number of
//! obtuse triangles).

use crate::error::{MeshError, Result};
use crate::mesh::TriMesh;
use crate::spectral::sparse::{SparseMatrix, assemble_pairs};
use crate::topology::Topology;

const NONE: u32 = u32::MAX;

/// An intrinsic triangulation: faces over the mesh's vertices with edge lengths.
#[derive(Clone, Debug)]
pub struct IntrinsicTriangulation {
    n_vertices: usize,
    /// Corner vertices of every face (counter-clockwise).
    pub faces: Vec<[u32; 3]>,
    /// `lengths[f][k]`: length of the edge of face `f` opposite corner `k`.
    pub lengths: Vec<[f64; 3]>,
    /// Halfedge `3 f + k` (the edge opposite corner `k` of face `f`) -> its twin.
    twin: Vec<u32>,
    /// Number of flips performed.
    pub flips: usize,
}

/// Area of a triangle from its side lengths (Kahan's stable Heron formula).
pub fn area_from_lengths(a: f64, b: f64, c: f64) -> f64 {
    let mut s = [a, b, c];
    s.sort_by(|x, y| y.total_cmp(x));
    let [a, b, c] = s;
    let p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    0.25 * p.max(0.0).sqrt()
}

/// Cotangent of the angle opposite side `a` in a triangle with sides `a, b, c`.
pub fn cot_from_lengths(a: f64, b: f64, c: f64) -> f64 {
    let area = area_from_lengths(a, b, c);
    if area <= 0.0 {
        return 0.0;
    }
    (b * b + c * c - a * a) / (4.0 * area)
}

impl IntrinsicTriangulation {
    /// The intrinsic Delaunay triangulation of `mesh`, with its topology (an
    /// edge shared by more than two faces is never flipped).
    pub fn delaunay(mesh: &TriMesh, topo: &Topology) -> Result<Self> {
        let faces = mesh.faces().to_vec();
        let nf = faces.len();
        let mut twin = vec![NONE; 3 * nf];
        for (e, fs) in (0..topo.n_edges()).map(|e| (e, topo.edge_faces.row(e))) {
            if fs.len() != 2 {
                continue;
            }
            let he: Vec<u32> = fs
                .iter()
                .map(|&f| {
                    let k = (0..3)
                        .find(|&k| topo.face_edges[f as usize][k] as usize == e)
                        .unwrap_or(0);
                    // face_edges[f][k] joins corners k, k+1: opposite corner k+2.
                    3 * f + ((k + 2) % 3) as u32
                })
                .collect();
            twin[he[0] as usize] = he[1];
            twin[he[1] as usize] = he[0];
        }
        let mut lengths: Vec<[f64; 3]> = (0..nf)
            .map(|f| {
                let c = mesh.face_corners(f);
                [
                    crate::geometry::dist(c[1], c[2]),
                    crate::geometry::dist(c[2], c[0]),
                    crate::geometry::dist(c[0], c[1]),
                ]
            })
            .collect();
        // Mollify: every triangle inequality holds with margin eps.
        let mean = lengths.iter().flatten().sum::<f64>() / (3 * nf).max(1) as f64;
        let eps = 1e-6 * mean;
        let mut delta = 0.0f64;
        for l in &lengths {
            for k in 0..3 {
                delta = delta.max(eps - (l[(k + 1) % 3] + l[(k + 2) % 3] - l[k]));
            }
        }
        if delta > 0.0 {
            lengths.iter_mut().flatten().for_each(|x| *x += delta);
        }
        let mut t = Self {
            n_vertices: mesh.n_vertices(),
            faces,
            lengths,
            twin,
            flips: 0,
        };
        t.flip_to_delaunay()?;
        Ok(t)
    }

    /// `cot alpha + cot beta` of the interior edge of halfedge `h`.
    fn cot_sum(&self, h: usize) -> f64 {
        let g = self.twin[h] as usize;
        let cot = |h: usize| {
            let l = self.lengths[h / 3];
            let k = h % 3;
            cot_from_lengths(l[k], l[(k + 1) % 3], l[(k + 2) % 3])
        };
        cot(h) + cot(g)
    }

    fn flip_to_delaunay(&mut self) -> Result<()> {
        let mut stack: Vec<u32> = (0..self.twin.len() as u32)
            .filter(|&h| self.twin[h as usize] != NONE && h < self.twin[h as usize])
            .collect();
        let limit = 50 * self.twin.len() + 1000;
        while let Some(h) = stack.pop() {
            let h = h as usize;
            if self.twin[h] == NONE || self.cot_sum(h) >= -1e-12 {
                continue;
            }
            let outer = self.flip(h);
            stack.extend(outer.iter().copied().filter(|&x| x != NONE));
            self.flips += 1;
            if self.flips > limit {
                return Err(MeshError::NotConverged {
                    iterations: self.flips,
                    residual: self.cot_sum(h),
                });
            }
        }
        Ok(())
    }

    /// Flip the edge of halfedge `h`; returns the four outer halfedges.
    fn flip(&mut self, h: usize) -> [u32; 4] {
        let g = self.twin[h] as usize;
        let (f, k) = (h / 3, h % 3);
        let (f2, k2) = (g / 3, g % 3);
        let t1 = self.faces[f];
        let t2 = self.faces[f2];
        let (a, i, j) = (t1[k], t1[(k + 1) % 3], t1[(k + 2) % 3]);
        let b = t2[k2];
        let l1 = self.lengths[f];
        let l2 = self.lengths[f2];
        let (ij, ja, ai) = (l1[k], l1[(k + 1) % 3], l1[(k + 2) % 3]);
        let (bj, ib) = (l2[(k2 + 2) % 3], l2[(k2 + 1) % 3]);
        let t_ai = self.twin[3 * f + (k + 2) % 3];
        let t_ja = self.twin[3 * f + (k + 1) % 3];
        let t_bj = self.twin[3 * f2 + (k2 + 2) % 3];
        let t_ib = self.twin[3 * f2 + (k2 + 1) % 3];
        // Angles at i on both sides of the diagonal, then the other diagonal.
        let angle = |opp: f64, s1: f64, s2: f64| {
            ((s1 * s1 + s2 * s2 - opp * opp) / (2.0 * s1 * s2))
                .clamp(-1.0, 1.0)
                .acos()
        };
        let theta = angle(ja, ai, ij) + angle(bj, ij, ib);
        let ab = (ai * ai + ib * ib - 2.0 * ai * ib * theta.cos())
            .max(0.0)
            .sqrt();
        // New faces: f = (a, i, b), f2 = (b, j, a).
        self.faces[f] = [a, i, b];
        self.lengths[f] = [ib, ab, ai];
        self.faces[f2] = [b, j, a];
        self.lengths[f2] = [ja, ab, bj];
        let mut link = |x: usize, y: u32| {
            self.twin[x] = y;
            if y != NONE {
                self.twin[y as usize] = x as u32;
            }
        };
        link(3 * f, t_ib);
        link(3 * f + 2, t_ai);
        link(3 * f2, t_ja);
        link(3 * f2 + 2, t_bj);
        link(3 * f + 1, (3 * f2 + 1) as u32);
        [t_ib, t_ai, t_ja, t_bj]
    }

    /// Whether every interior edge is Delaunay (up to `tol` in the cotangent sum).
    pub fn is_delaunay(&self, tol: f64) -> bool {
        (0..self.twin.len()).all(|h| self.twin[h] == NONE || self.cot_sum(h) >= -tol)
    }

    /// Intrinsic face areas.
    pub fn face_areas(&self) -> Vec<f64> {
        self.lengths
            .iter()
            .map(|l| area_from_lengths(l[0], l[1], l[2]))
            .collect()
    }

    /// The cotangent stiffness matrix and lumped mass of the intrinsic
    /// triangulation.
    pub fn cotan_laplacian(&self) -> (SparseMatrix, Vec<f64>) {
        let mut pairs = Vec::with_capacity(3 * self.faces.len());
        let mut mass = vec![0.0; self.n_vertices];
        for (t, l) in self.faces.iter().zip(&self.lengths) {
            let area = area_from_lengths(l[0], l[1], l[2]);
            for k in 0..3 {
                mass[t[k] as usize] += area / 3.0;
                let w = 0.5 * cot_from_lengths(l[k], l[(k + 1) % 3], l[(k + 2) % 3]);
                pairs.push((t[(k + 1) % 3], t[(k + 2) % 3], w));
            }
        }
        (assemble_pairs(self.n_vertices, &pairs), mass)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::spectral::laplacian::{LaplacianKind, laplacian};

    #[test]
    fn delaunay_mesh_is_left_alone_and_matches_the_cotan_laplacian() {
        let m = shapes::icosphere(2, 1.0);
        let it = IntrinsicTriangulation::delaunay(&m, &m.topology()).unwrap();
        assert_eq!(it.flips, 0);
        let (l, mass) = it.cotan_laplacian();
        let op = laplacian(&m, &m.topology(), LaplacianKind::Cotan).unwrap();
        let x: Vec<f64> = (0..m.n_vertices())
            .map(|i| (i as f64 * 0.7).sin())
            .collect();
        let mut a = vec![0.0; x.len()];
        let mut b = vec![0.0; x.len()];
        op.apply_stiffness(&x, &mut a);
        let other = crate::spectral::laplacian::Operator {
            stiffness: l,
            ..op.clone()
        };
        other.apply_stiffness(&x, &mut b);
        for i in 0..x.len() {
            assert!((a[i] - b[i]).abs() < 1e-9, "{i}");
            assert!((mass[i] - op.mass[i]).abs() < 1e-9);
        }
    }

    #[test]
    fn obtuse_pair_is_flipped_and_area_is_kept() {
        // Two thin triangles sharing a long edge: not Delaunay.
        let m = TriMesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [4.0, 0.0, 0.0],
                [2.0, 0.3, 0.0],
                [2.0, -0.3, 0.0],
            ],
            vec![[0, 1, 2], [1, 0, 3]],
        )
        .unwrap();
        let it = IntrinsicTriangulation::delaunay(&m, &m.topology()).unwrap();
        assert_eq!(it.flips, 1);
        assert!(it.is_delaunay(1e-12));
        let area: f64 = it.face_areas().iter().sum();
        assert!((area - m.area()).abs() < 1e-5);
        // The new diagonal joins 2 and 3: length 0.6.
        let has = it.faces.iter().zip(&it.lengths).any(|(t, l)| {
            (0..3).any(|k| {
                let (p, q) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                ((p, q) == (2, 3) || (p, q) == (3, 2)) && (l[k] - 0.6).abs() < 1e-5
            })
        });
        assert!(has);
        let (l, _) = it.cotan_laplacian();
        // All off-diagonal entries are now non-positive (non-negative weights).
        let cp = l.symbolic().col_ptr();
        let ri = l.symbolic().row_idx();
        for j in 0..4 {
            for p in cp[j]..cp[j + 1] {
                if ri[p] != j {
                    assert!(l.val()[p] <= 1e-12);
                }
            }
        }
    }
}
