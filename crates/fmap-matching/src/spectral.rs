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

/// Per-face gradient of a function given at the vertices (`u[v]`), on a face
/// with corners `p` and unit normal `nrm` and area `area`.
fn gradient(p: [Vec3; 3], nrm: Vec3, area: f64, u: [f64; 3]) -> Vec3 {
    // grad u = sum_c u_c (n x e_c) / (2 A), e_c the edge opposite corner c.
    let mut g = [0.0; 3];
    for c in 0..3 {
        let e = geometry::sub(p[(c + 2) % 3], p[(c + 1) % 3]);
        g = geometry::add(g, geometry::scale(geometry::cross(nrm, e), u[c]));
    }
    geometry::scale(g, 1.0 / (2.0 * area))
}

/// The orientation operator of descriptor column `c` in the reduced basis
/// (Ren et al. 2018): `O_ij = integral phi_i <n, grad f x grad phi_j>`, per face
/// with the face's mean of `phi_i`. Reversing the orientation of the surface
/// flips its sign, so a map that commutes with it preserves orientation.
pub fn orientation(
    shape: &Shape,
    s: &Spectral,
    f: &[f64],
    e: usize,
    c: usize,
    k: usize,
) -> Mat<f64> {
    let mesh = shape.mesh();
    let pos = mesh.positions();
    let mut out = Mat::zeros(k, k);
    let mut grads = vec![[0.0; 3]; k];
    for t in mesh.faces() {
        let p = t.map(|v| pos[v as usize]);
        let nr = geometry::cross(geometry::sub(p[1], p[0]), geometry::sub(p[2], p[0]));
        let len = geometry::norm(nr);
        if len <= 0.0 {
            continue;
        }
        let nrm = geometry::scale(nr, 1.0 / len);
        let area = 0.5 * len;
        let gf = gradient(p, nrm, area, t.map(|v| f[v as usize * e + c]));
        for (j, g) in grads.iter_mut().enumerate() {
            *g = gradient(p, nrm, area, t.map(|v| s.phi[(v as usize, j)]));
        }
        // Face area times gradients of two functions: unchanged by scaling.
        let w = area;
        let o: Vec<f64> = grads
            .iter()
            .map(|g| w * geometry::dot(nrm, geometry::cross(gf, *g)))
            .collect();
        for i in 0..k {
            let mean_i = t.iter().map(|&v| s.phi[(v as usize, i)]).sum::<f64>() / 3.0;
            for (j, oj) in o.iter().enumerate() {
                out[(i, j)] += mean_i * oj;
            }
        }
    }
    out
}
