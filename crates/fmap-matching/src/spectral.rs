//! Per-shape spectral data: the cotangent basis, wave kernel signatures and
//! the descriptor operators in the reduced basis.

use faer::Mat;
use mesh_core::geometry::{self, Vec3};
use mesh_core::{LaplacianKind, MatchError, Shape};

/// What the functional map needs of one shape.
#[derive(Debug)]
pub struct Spectral {
    /// `n x K` eigenfunctions (the constant one first), mass-orthonormal.
    pub phi: Mat<f64>,
    /// Eigenvalues times the area (unchanged by a global scaling).
    pub values: Vec<f64>,
    /// Lumped mass divided by the area.
    pub mass: Vec<f64>,
    /// The surface area.
    pub area: f64,
}

impl Spectral {
    /// The first `k` eigenpairs of the cotangent Laplacian (shared with any
    /// other method asking the shape for that basis).
    pub fn new(shape: &Shape, k: usize, cancel: &mesh_core::Cancel) -> Result<Self, MatchError> {
        let op = shape.operator(LaplacianKind::Cotan)?;
        if op.null_space.len() != 1 {
            return Err(MatchError::Components {
                what: "the mesh",
                found: op.null_space.len(),
            });
        }
        let basis = shape.eigenbasis_until(LaplacianKind::Cotan, k, cancel)?;
        let area: f64 = op.mass.iter().sum();
        let n = op.n();
        // With the mass divided by the area, the eigenfunctions scale by
        // sqrt(area) to stay orthonormal, and the eigenvalues by the area.
        let s = area.sqrt();
        let phi = Mat::from_fn(n, k, |i, j| s * basis.vectors[(i, j)]);
        Ok(Self {
            phi,
            values: basis.values[..k].iter().map(|l| l * area).collect(),
            mass: op.mass.iter().map(|m| m / area).collect(),
            area,
        })
    }

    /// Number of vertices.
    pub fn n(&self) -> usize {
        self.phi.nrows()
    }

    /// The wave kernel signature (Aubry et al. 2011) at `energies` (logs of
    /// area-normalized eigenvalues) with width `sigma`, from eigenpairs
    /// `1..k`: `n x E`, row-major, each column scaled to unit mass norm.
    pub fn wks(&self, energies: &[f64], sigma: f64, k: usize) -> Vec<f64> {
        let n = self.n();
        let e = energies.len();
        let logs: Vec<f64> = self.values[1..k]
            .iter()
            .map(|l| l.max(1e-12).ln())
            .collect();
        let weights: Vec<Vec<f64>> = energies
            .iter()
            .map(|&en| {
                let w: Vec<f64> = logs
                    .iter()
                    .map(|l| (-(en - l) * (en - l) / (2.0 * sigma * sigma)).exp())
                    .collect();
                let s: f64 = w.iter().sum::<f64>().max(1e-300);
                w.into_iter().map(|x| x / s).collect()
            })
            .collect();
        let mut out = vec![0.0; n * e];
        for i in 0..n {
            for (c, w) in weights.iter().enumerate() {
                let mut s = 0.0;
                for (j, wj) in w.iter().enumerate() {
                    let v = self.phi[(i, j + 1)];
                    s += wj * v * v;
                }
                out[i * e + c] = s;
            }
        }
        for c in 0..e {
            let norm = (0..n)
                .map(|i| self.mass[i] * out[i * e + c] * out[i * e + c])
                .sum::<f64>()
                .sqrt()
                .max(1e-300);
            for i in 0..n {
                out[i * e + c] /= norm;
            }
        }
        out
    }

    /// `Phi_k^T M F` for descriptors `f` (`n x e`, row-major): `k x e`.
    pub fn project(&self, f: &[f64], e: usize, k: usize) -> Mat<f64> {
        let n = self.n();
        Mat::from_fn(k, e, |a, c| {
            (0..n)
                .map(|i| self.phi[(i, a)] * self.mass[i] * f[i * e + c])
                .sum()
        })
    }

    /// The multiplication operator of descriptor column `c` in the reduced
    /// basis: `Phi_k^T M diag(f) Phi_k`.
    pub fn multiplication(&self, f: &[f64], e: usize, c: usize, k: usize) -> Mat<f64> {
        let n = self.n();
        let mut out = Mat::zeros(k, k);
        for i in 0..n {
            let w = self.mass[i] * f[i * e + c];
            for a in 0..k {
                let pa = w * self.phi[(i, a)];
                for b in a..k {
                    out[(a, b)] += pa * self.phi[(i, b)];
                }
            }
        }
        for a in 0..k {
            for b in 0..a {
                out[(a, b)] = out[(b, a)];
            }
        }
        out
    }
}

/// What the orientation operators of one shape share, computed once for
/// all its descriptors: per face with positive area its corners, unit
/// normal and area, the edge terms of its gradients, and the gradients
/// and face means of the first `k` basis functions. Memory `O(F k)`.
pub struct OrientationFrames {
    faces: Vec<Frame>,
    /// `grads[f * k + j]`: the gradient of `phi_j` on face `f`.
    grads: Vec<Vec3>,
    /// `means[f * k + i]`: the mean of `phi_i` over the corners of face `f`.
    means: Vec<f64>,
    k: usize,
}

struct Frame {
    corners: [u32; 3],
    nrm: Vec3,
    area: f64,
    /// `n x e_c`, with `e_c` the edge opposite corner `c`.
    edges: [Vec3; 3],
}

impl Frame {
    /// The gradient of a function with values `u` at the corners:
    /// `sum_c u_c (n x e_c) / (2 A)`.
    fn gradient(&self, u: [f64; 3]) -> Vec3 {
        let mut g = [0.0; 3];
        for (e, uc) in self.edges.iter().zip(u) {
            g = geometry::add(g, geometry::scale(*e, uc));
        }
        geometry::scale(g, 1.0 / (2.0 * self.area))
    }
}

impl OrientationFrames {
    /// The frames of `shape` for the first `k` functions of its basis `s`.
    pub fn new(shape: &Shape, s: &Spectral, k: usize) -> Self {
        let mesh = shape.mesh();
        let pos = mesh.positions();
        let mut faces = Vec::new();
        let mut grads = Vec::new();
        let mut means = Vec::new();
        for t in mesh.faces() {
            let p = t.map(|v| pos[v as usize]);
            let nr = geometry::cross(geometry::sub(p[1], p[0]), geometry::sub(p[2], p[0]));
            let len = geometry::norm(nr);
            if len <= 0.0 {
                continue;
            }
            let nrm = geometry::scale(nr, 1.0 / len);
            let edges = [0, 1, 2]
                .map(|c| geometry::cross(nrm, geometry::sub(p[(c + 2) % 3], p[(c + 1) % 3])));
            let frame = Frame {
                corners: *t,
                nrm,
                area: 0.5 * len,
                edges,
            };
            for j in 0..k {
                grads.push(frame.gradient(t.map(|v| s.phi[(v as usize, j)])));
            }
            for i in 0..k {
                means.push(t.iter().map(|&v| s.phi[(v as usize, i)]).sum::<f64>() / 3.0);
            }
            faces.push(frame);
        }
        Self {
            faces,
            grads,
            means,
            k,
        }
    }

    /// The orientation operator of descriptor column `c` of `f` (`n x e`,
    /// row-major) in the reduced basis (Ren et al. 2018): `O_ij = integral
    /// phi_i <n, grad f x grad phi_j>`, per face with the face's mean of
    /// `phi_i`. Reversing the orientation of the surface flips its sign, so
    /// a map that commutes with it preserves orientation.
    pub fn operator(&self, f: &[f64], e: usize, c: usize) -> Mat<f64> {
        let k = self.k;
        let mut out = Mat::zeros(k, k);
        let mut o = vec![0.0; k];
        for (face, frame) in self.faces.iter().enumerate() {
            let gf = frame.gradient(frame.corners.map(|v| f[v as usize * e + c]));
            // Face area times gradients of two functions: unchanged by scaling.
            let w = frame.area;
            for (oj, g) in o.iter_mut().zip(&self.grads[face * k..(face + 1) * k]) {
                *oj = w * geometry::dot(frame.nrm, geometry::cross(gf, *g));
            }
            for (i, mean_i) in self.means[face * k..(face + 1) * k].iter().enumerate() {
                for (j, oj) in o.iter().enumerate() {
                    out[(i, j)] += mean_i * oj;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;

    #[test]
    fn the_orientation_operator_changes_sign_with_the_orientation() {
        let mesh = shapes::icosphere(2, 1.0);
        let flipped_faces = mesh.faces().iter().map(|t| [t[0], t[2], t[1]]).collect();
        let flipped = mesh_core::TriMesh::new(mesh.positions().to_vec(), flipped_faces)
            .unwrap_or_else(|e| panic!("{e}"));
        let (k, e) = (6, 2);
        let shape = Shape::new("x", mesh.clone());
        let s =
            Spectral::new(&shape, k, &mesh_core::Cancel::never()).unwrap_or_else(|e| panic!("{e}"));
        // Two descriptors that are not symmetric about any plane.
        let f: Vec<f64> = mesh
            .positions()
            .iter()
            .flat_map(|p| [p[0] + 0.3 * p[1] * p[2], (2.0 * p[1]).sin() + p[0] * p[2]])
            .collect();
        let direct = OrientationFrames::new(&shape, &s, k);
        let reversed = OrientationFrames::new(&Shape::new("x", flipped), &s, k);
        for c in 0..e {
            let (a, b) = (direct.operator(&f, e, c), reversed.operator(&f, e, c));
            assert!(a.norm_max() > 1e-3, "{}", a.norm_max());
            assert!((&a + &b).norm_max() <= 1e-12 * a.norm_max());
            // A reference written out: per face, the area times the mean
            // of phi_i times <n, grad f x grad phi_j>.
            let pos = mesh.positions();
            let mut want = Mat::<f64>::zeros(k, k);
            for t in mesh.faces() {
                let p = t.map(|v| pos[v as usize]);
                let nr = geometry::cross(geometry::sub(p[1], p[0]), geometry::sub(p[2], p[0]));
                let area = 0.5 * geometry::norm(nr);
                let n = geometry::scale(nr, 0.5 / area);
                let grad = |u: [f64; 3]| {
                    (0..3).fold([0.0; 3], |g, c| {
                        let edge = geometry::sub(p[(c + 2) % 3], p[(c + 1) % 3]);
                        geometry::add(
                            g,
                            geometry::scale(geometry::cross(n, edge), u[c] / (2.0 * area)),
                        )
                    })
                };
                let gf = grad(t.map(|v| f[v as usize * e + c]));
                for i in 0..k {
                    let mean = t.iter().map(|&v| s.phi[(v as usize, i)]).sum::<f64>() / 3.0;
                    for j in 0..k {
                        let gj = grad(t.map(|v| s.phi[(v as usize, j)]));
                        want[(i, j)] += area * mean * geometry::dot(n, geometry::cross(gf, gj));
                    }
                }
            }
            assert!((&a - &want).norm_max() <= 1e-12 * a.norm_max());
        }
    }
}
