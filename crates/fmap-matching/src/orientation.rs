//! The surface's orientation as features of the map's nearest-neighbour
//! steps, so that a map that mixes the two sides of a mirror-symmetric
//! shape costs more than either side.
//!
//! For two descriptors `f_a, f_b` (wave kernel signatures, intrinsic and
//! unchanged by a mirror of a symmetric null), the field
//! `g_ab = <n, grad f_a x grad f_b>` is the area form on their gradients:
//! intrinsic too, but it changes sign with the orientation (Ren et al.
//! 2018 build their orientation operators on the same product). On a null
//! that is its own mirror image, `g_ab` is therefore antisymmetric, and an
//! orientation-preserving map `T` carries it, `g^Y = g^X o T`, while its
//! mirror image carries `-g^X`. Each field is averaged to the vertices,
//! smoothed by projection onto the first [`SMOOTH_K`] eigenfunctions,
//! and scaled to unit mass norm on its shape.
//!
//! A map's sign `s` is the side it mostly reads (the sign of
//! `sum_y <g^Y(y), g^X(T(y))>`); its nearest-neighbour steps then search
//! in `[Phi_Y | w g^Y]` against `[Phi_X C^T | s w g^X]`, so the term
//! `w^2 |g^Y(y) - s g^X(T(y))|^2` joins the spectral energy: zero for a
//! consistent map of either side, large where a part reads the other
//! side. `w` is `weight * sqrt(k / q)` at size `k` with `q` fields, so the
//! fields weigh alike against embeddings of every size.
//!
//! Cost: `O(F q)` for the fields, `O(N q SMOOTH_K)` for their smoothing.

use crate::spectral::Spectral;
use faer::Mat;
use mesh_core::Shape;
use mesh_core::geometry;

/// Eigenfunctions the fields are smoothed onto.
pub const SMOOTH_K: usize = 30;

/// The descriptor pairs whose area forms are the fields, as fractions of
/// the descriptor count (low energies are smooth, high ones local).
const PAIRS: [(f64, f64); 4] = [(0.0, 0.25), (0.25, 0.5), (0.0, 0.5), (0.5, 0.75)];

/// One shape's orientation fields: `n x q`, row-major, each column of unit
/// mass norm.
#[derive(Clone, Debug)]
pub struct Fields {
    /// The fields at every vertex, row by row.
    pub values: Vec<f64>,
    /// Fields per vertex.
    pub q: usize,
}

impl Fields {
    /// The fields of `shape` from its descriptors `f` (`n x e`, row-major)
    /// and its basis `s`.
    pub fn new(shape: &Shape, s: &Spectral, f: &[f64], e: usize) -> Self {
        let mesh = shape.mesh();
        let n = mesh.n_vertices();
        let pos = mesh.positions();
        let pairs: Vec<(usize, usize)> = PAIRS
            .iter()
            .map(|&(a, b)| {
                let at = |t: f64| ((t * e as f64) as usize).min(e.saturating_sub(1));
                (at(a), at(b))
            })
            .filter(|(a, b)| a != b)
            .collect();
        let q = pairs.len();
        let mut raw = vec![0.0; n * q];
        let mut weight = vec![0.0; n];
        for t in mesh.faces() {
            let p = t.map(|v| pos[v as usize]);
            let nr = geometry::cross(geometry::sub(p[1], p[0]), geometry::sub(p[2], p[0]));
            let twice_area = geometry::norm(nr);
            if twice_area <= 0.0 {
                continue;
            }
            let nrm = geometry::scale(nr, 1.0 / twice_area);
            // grad u = sum_c u_c (n x e_c) / (2 A), e_c opposite corner c.
            let rotated = [0, 1, 2]
                .map(|c| geometry::cross(nrm, geometry::sub(p[(c + 2) % 3], p[(c + 1) % 3])));
            let grad = |col: usize| {
                (0..3).fold([0.0; 3], |g, c| {
                    let u = f[t[c] as usize * e + col];
                    geometry::add(g, geometry::scale(rotated[c], u / twice_area))
                })
            };
            let area = 0.5 * twice_area;
            for (j, &(a, b)) in pairs.iter().enumerate() {
                // Times the shape's area: the form is then unchanged by a
                // global scaling.
                let form = s.area * geometry::dot(nrm, geometry::cross(grad(a), grad(b)));
                for &v in t {
                    raw[v as usize * q + j] += area * form;
                }
            }
            for &v in t {
                weight[v as usize] += area;
            }
        }
        for (v, &w) in weight.iter().enumerate() {
            if w > 0.0 {
                for j in 0..q {
                    raw[v * q + j] /= w;
                }
            }
        }
        let k = SMOOTH_K.min(s.phi.ncols());
        let coefficients = s.project(&raw, q, k);
        let mut values = vec![0.0; n * q];
        for j in 0..q {
            for v in 0..n {
                values[v * q + j] = (0..k).map(|i| s.phi[(v, i)] * coefficients[(i, j)]).sum();
            }
            let norm = (0..n)
                .map(|v| s.mass[v] * values[v * q + j] * values[v * q + j])
                .sum::<f64>()
                .sqrt();
            if norm > 0.0 {
                for v in 0..n {
                    values[v * q + j] /= norm;
                }
            }
        }
        Self { values, q }
    }

    /// The fields at the vertices `at`, one row each.
    pub fn rows(&self, at: &[u32]) -> Mat<f64> {
        Mat::from_fn(at.len(), self.q, |r, j| {
            self.values[at[r] as usize * self.q + j]
        })
    }
}

/// Both shapes' fields where a search reads them, and the term's weight.
#[derive(Clone, Debug)]
pub struct Orientation {
    /// X's fields at its points (`nx x q`).
    pub gx: Mat<f64>,
    /// Y's fields at its points (`ny x q`).
    pub gy: Mat<f64>,
    /// The term's weight against an embedding of size `q` ([`weight_at`](Self::weight_at)).
    pub weight: f64,
}

impl Orientation {
    /// The fields' weight at embedding size `k`: `weight * sqrt(k / q)`.
    pub fn weight_at(&self, k: usize) -> f64 {
        self.weight * (k as f64 / self.gx.ncols().max(1) as f64).sqrt()
    }

    /// The side the map `t` (each point of Y to a point of X) reads: +1
    /// where its fields agree with X's carried as they are, -1 where with
    /// their negatives (+1 on a tie).
    pub fn sign_of(&self, t: &[u32]) -> f64 {
        let q = self.gx.ncols();
        let agreement: f64 = t
            .iter()
            .enumerate()
            .map(|(r, &u)| {
                (0..q)
                    .map(|j| self.gy[(r, j)] * self.gx[(u as usize, j)])
                    .sum::<f64>()
            })
            .sum();
        if agreement < 0.0 { -1.0 } else { 1.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;

    #[test]
    fn the_fields_change_sign_with_the_orientation_and_not_with_scale() {
        let mesh = shapes::icosphere(3, 1.0);
        let flipped = mesh_core::TriMesh::new(
            mesh.positions().to_vec(),
            mesh.faces().iter().map(|t| [t[0], t[2], t[1]]).collect(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let scaled = mesh_core::TriMesh::new(
            mesh.positions()
                .iter()
                .map(|p| p.map(|c| 3.0 * c))
                .collect(),
            mesh.faces().to_vec(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        // Descriptors that no plane mirrors: the fields are not zero.
        let e = 8;
        let f: Vec<f64> = mesh
            .positions()
            .iter()
            .flat_map(|p| {
                (0..e).map(move |c| {
                    let c = c as f64;
                    (p[0] * (1.0 + c)).sin() + p[1] * p[2] * c + (p[2] - 0.3 * c * p[0]).cos()
                })
            })
            .collect();
        let fields = |m: &mesh_core::TriMesh| {
            let shape = Shape::new("x", m.clone());
            let s = Spectral::new(&shape, 40, &mesh_core::Cancel::never())
                .unwrap_or_else(|e| panic!("{e}"));
            Fields::new(&shape, &s, &f, e)
        };
        let (direct, reversed, larger) = (fields(&mesh), fields(&flipped), fields(&scaled));
        assert_eq!(direct.q, 4);
        let largest = direct.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(largest > 0.5, "{largest}");
        for ((a, b), c) in direct
            .values
            .iter()
            .zip(&reversed.values)
            .zip(&larger.values)
        {
            assert!((a + b).abs() <= 1e-9 * largest, "{a} {b}");
            assert!((a - c).abs() <= 1e-6 * largest, "{a} {c}");
        }
    }

    #[test]
    fn a_map_reads_the_side_its_fields_agree_with() {
        let gx = Mat::from_fn(5, 2, |r, j| (r as f64 - 2.0) * (1.0 + j as f64));
        let o = Orientation {
            gx: gx.clone(),
            gy: gx.clone(),
            weight: 1.0,
        };
        let identity = [0, 1, 2, 3, 4];
        let reversed = [4, 3, 2, 1, 0];
        assert_eq!(o.sign_of(&identity), 1.0);
        assert_eq!(o.sign_of(&reversed), -1.0);
        assert!((o.weight_at(8) - 2.0).abs() < 1e-12);
    }
}
