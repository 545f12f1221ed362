//! The heat method (Crane, Weischedel & Wardetzky 2013).
//!
//! 1. Diffuse heat from the sources for a short time `t`:
//!    `(M + t L) u = u_0` (one backward Euler step; `L` the cotangent stiffness,
//!    `M` the lumped mass, `u_0` the indicator of the sources).
//! 2. Normalize its gradient per face: `X = -grad u / |grad u|`.
//! 3. Recover the distance from `L phi = -div X` (the integrated divergence at each
//!    vertex), and shift `phi` so that it vanishes at the sources.
//!
//! `t = c h^2` with `h` the mean edge length (`c = 1` by default), so one default
//! holds at any resolution and under global scaling. Both matrices are factored
//! once per shape (sparse Cholesky); the Poisson matrix is `L + eps M` with a tiny
//! `eps` (`1e-10` of the largest `L_ii / M_ii`) and a right-hand side projected to
//! zero mean on every component, which removes the constant null space. Per
//! source: two sparse triangular solve pairs and `O(F)` work; several sources are
//! solved as one block.
//!
//! Known limitation: on the plain cotangent Laplacian the method is not yet as
//! accurate as it must be. Against exact geodesics its mean relative error at
//! `c = 1` is 18.8% on SHREC'10 dog0 and 12.4% on TOSCA david0, shrinking to about
//! 1-3% at `c = 4` on dog0 (the field underestimates far from the source); the
//! flat-grid test holds it to 4%. An intrinsic Delaunay Laplacian is the usual
//! remedy and is the next step (issue 3).

use crate::source::{Source, seeds, vertex_weights};
use mesh_core::cholesky::Cholesky;
use mesh_core::laplacian::{LaplacianKind, laplacian};
use mesh_core::{MeshError, Result, Topology, TriMesh, geometry};

/// Parameters of the heat method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeatParams {
    /// `t = time_factor * h^2`, `h` the mean edge length (default 1).
    pub time_factor: f64,
}

impl Default for HeatParams {
    fn default() -> Self {
        Self { time_factor: 1.0 }
    }
}

impl HeatParams {
    /// Check the parameters.
    pub fn validate(&self) -> Result<()> {
        if !(self.time_factor > 0.0 && self.time_factor.is_finite()) {
            return Err(MeshError::InvalidParameter {
                name: "time_factor",
                reason: format!("must be positive and finite, got {}", self.time_factor),
            });
        }
        Ok(())
    }
}

/// The heat method, factored for one mesh.
#[derive(Debug)]
pub struct HeatMethod {
    heat: Cholesky,
    poisson: Cholesky,
    faces: Vec<[u32; 3]>,
    /// Per face: `N x e_k / (2 A)` for the edge `e_k` opposite corner `k`, the
    /// gradient of the hat function of corner `k`.
    grads: Vec<[[f64; 3]; 3]>,
    /// Per face: half the cotangent of the angle at corner `k`.
    half_cot: Vec<[f64; 3]>,
    /// Per face: the corner positions, for the divergence.
    corners: Vec<[[f64; 3]; 3]>,
    component_of: Vec<u32>,
    component_size: Vec<usize>,
    mesh: TriMesh,
}

impl HeatMethod {
    /// Factor the heat and Poisson systems of `mesh`.
    pub fn new(mesh: &TriMesh, topo: &Topology, params: HeatParams) -> Result<Self> {
        params.validate()?;
        let op = laplacian(mesh, topo, LaplacianKind::Cotan)?;
        let h = mesh.mean_edge_length();
        let t = params.time_factor * h * h;
        let n = mesh.n_vertices();
        let mut heat = op.stiffness.clone();
        let mut poisson = op.stiffness.clone();
        let mut ratio = 0.0f64;
        {
            let (sym, val) = op.stiffness.parts();
            for j in 0..n {
                for p in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                    if sym.row_idx()[p] == j {
                        ratio = ratio.max(val[p] / op.mass[j]);
                    }
                }
            }
        }
        let eps = 1e-10 * ratio;
        for (mat, scale, add) in [(&mut heat, t, 1.0), (&mut poisson, 1.0, eps)] {
            let (sym, val) = mat.parts_mut();
            for j in 0..n {
                for p in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                    val[p] *= scale;
                    if sym.row_idx()[p] == j {
                        val[p] += add * op.mass[j];
                    }
                }
            }
        }
        let heat = Cholesky::new(&heat)?;
        let poisson = Cholesky::new(&poisson)?;
        let faces = mesh.faces().to_vec();
        let mut grads = Vec::with_capacity(faces.len());
        let mut half_cot = Vec::with_capacity(faces.len());
        let mut corners = Vec::with_capacity(faces.len());
        for f in 0..faces.len() {
            let c = mesh.face_corners(f);
            let nrm = geometry::cross(geometry::sub(c[1], c[0]), geometry::sub(c[2], c[0]));
            let a2 = geometry::norm(nrm);
            let mut g = [[0.0; 3]; 3];
            let mut hc = [0.0; 3];
            if a2 > 0.0 {
                let unit = geometry::scale(nrm, 1.0 / a2);
                for k in 0..3 {
                    let e = geometry::sub(c[(k + 2) % 3], c[(k + 1) % 3]);
                    g[k] = geometry::scale(geometry::cross(unit, e), 1.0 / a2);
                    hc[k] = 0.5
                        * geometry::cotangent(c[k], c[(k + 1) % 3], c[(k + 2) % 3]).unwrap_or(0.0);
                }
            }
            grads.push(g);
            half_cot.push(hc);
            corners.push(c);
        }
        let component_of = topo.component_of().to_vec();
        let mut component_size = vec![0usize; topo.n_components()];
        for &c in &component_of {
            component_size[c as usize] += 1;
        }
        Ok(Self {
            heat,
            poisson,
            faces,
            grads,
            half_cot,
            corners,
            component_of,
            component_size,
            mesh: mesh.clone(),
        })
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.component_of.len()
    }

    /// Distances from the nearest of `sources` to every vertex.
    pub fn distances(&self, sources: &[Source], out: &mut [f64]) -> Result<()> {
        self.distances_batch(&[sources], &mut [out])
    }

    /// Several distance fields at once (one block of solves): `out[i]` receives the
    /// field of `sources[i]`.
    pub fn distances_batch(&self, sources: &[&[Source]], out: &mut [&mut [f64]]) -> Result<()> {
        let n = self.n_vertices();
        let k = sources.len();
        if out.len() != k || out.iter().any(|o| o.len() != n) {
            return Err(MeshError::SizeMismatch {
                reason: format!("{} output rows for {k} fields of {n} vertices", out.len()),
            });
        }
        // Each source as weights on vertices: 1 on a vertex, the barycentric
        // coordinates on the corners of a face point.
        let weight_sets: Vec<Vec<(u32, f64)>> = sources
            .iter()
            .map(|s| {
                seeds(&self.mesh, s)?;
                Ok(s.iter()
                    .flat_map(|src| vertex_weights(&self.mesh, src))
                    .collect())
            })
            .collect::<Result<_>>()?;
        // 1. Heat from the sources' indicator.
        let mut u = faer::Mat::<f64>::zeros(n, k);
        for (j, s) in weight_sets.iter().enumerate() {
            for &(v, w) in s {
                u[(v as usize, j)] += w;
            }
        }
        self.heat.solve_in_place(u.as_mut());
        // 2-3. Normalized gradient and its divergence.
        let mut div = faer::Mat::<f64>::zeros(n, k);
        for j in 0..k {
            for (f, t) in self.faces.iter().enumerate() {
                let g = &self.grads[f];
                let mut grad = [0.0; 3];
                for c in 0..3 {
                    grad = geometry::add(grad, geometry::scale(g[c], u[(t[c] as usize, j)]));
                }
                let l = geometry::norm(grad);
                if l.is_nan() || l <= 0.0 {
                    continue;
                }
                let x = geometry::scale(grad, -1.0 / l);
                let p = &self.corners[f];
                let hc = &self.half_cot[f];
                // Integrated divergence at corner c:
                // 1/2 sum cot(theta_1) (e_1 . X) + cot(theta_2) (e_2 . X).
                for c in 0..3 {
                    let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
                    let e1 = geometry::sub(p[c1], p[c]);
                    let e2 = geometry::sub(p[c2], p[c]);
                    div[(t[c] as usize, j)] +=
                        hc[c2] * geometry::dot(e1, x) + hc[c1] * geometry::dot(e2, x);
                }
            }
            // L phi = -div: project the right-hand side to zero mean per component.
            let mut sum = vec![0.0; self.component_size.len()];
            for v in 0..n {
                div[(v, j)] = -div[(v, j)];
                sum[self.component_of[v] as usize] += div[(v, j)];
            }
            for v in 0..n {
                let c = self.component_of[v] as usize;
                div[(v, j)] -= sum[c] / self.component_size[c] as f64;
            }
        }
        self.poisson.solve_in_place(div.as_mut());
        // Shift: zero at the sources (on each component, the smallest value of
        // phi interpolated at a source).
        for (j, srcs) in sources.iter().enumerate() {
            let mut shift = vec![f64::INFINITY; self.component_size.len()];
            for src in srcs.iter() {
                let w = vertex_weights(&self.mesh, src);
                let c = self.component_of[w[0].0 as usize] as usize;
                let at: f64 = w.iter().map(|&(v, a)| a * div[(v as usize, j)]).sum();
                shift[c] = shift[c].min(at);
            }
            for v in 0..n {
                let c = self.component_of[v] as usize;
                out[j][v] = if shift[c].is_finite() {
                    (div[(v, j)] - shift[c]).max(0.0)
                } else {
                    f64::INFINITY
                };
            }
        }
        Ok(())
    }
}
