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
//! once per shape (sparse Cholesky); in the Poisson matrix one vertex of each
//! component is pinned (its row and column replaced by the identity) and the
//! right-hand side is made to sum to zero on every component, which removes the
//! constant null space exactly. Per
//! source: two sparse triangular solve pairs and `O(F)` work; several sources are
//! solved as one block.
//!
//! The matrices are those of the mesh's intrinsic Delaunay triangulation
//! ([`mesh_core::intrinsic`]), whose cotangent weights are all non-negative.
//! Gradients and divergences are computed in each intrinsic triangle's own plane,
//! from its edge lengths. Mean relative error against exact geodesics
//! (`cargo test -p geodesics --test exact_real -- --nocapture`):
//!
//! | mesh | plain cotangent, `L + eps M` | intrinsic Delaunay, `L + eps M` | intrinsic Delaunay, pinned |
//! |---|---|---|---|
//! | SHREC'10 dog0 (3 sources) | 18.8% | 1.26% | 1.21% |
//! | TOSCA david0 (2 sources) | 12.4% | 14.8% | 2.98% |
//!
//! The remaining error on david0 is a systematic underestimate of 2-5% that
//! shrinks with larger `t` (1.4% at `c = 2`); averaging Neumann and Dirichlet heat
//! flows at the boundary, as Crane et al. suggest, changed nothing there.

use crate::source::{Source, validated, vertex_weights};
use mesh_core::cholesky::Cholesky;
use mesh_core::intrinsic::{IntrinsicTriangulation, cot_from_lengths};
use mesh_core::{MeshError, Result, Topology, TriMesh};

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
    /// Faces of the intrinsic Delaunay triangulation.
    faces: Vec<[u32; 3]>,
    /// Per face, laid out in its own plane: the corners' 2-D positions.
    corners: Vec<[[f64; 2]; 3]>,
    /// Per face: the gradient of the hat function of corner `k` (2-D).
    grads: Vec<[[f64; 2]; 3]>,
    /// Per face: half the cotangent of the angle at corner `k`.
    half_cot: Vec<[f64; 3]>,
    component_of: Vec<u32>,
    component_area: Vec<f64>,
    mass: Vec<f64>,
    pinned: Vec<u32>,
    mesh: TriMesh,
    /// Edge flips made by the intrinsic Delaunay triangulation.
    pub flips: usize,
}

impl HeatMethod {
    /// Factor the heat and Poisson systems of `mesh`, on its intrinsic Delaunay
    /// triangulation.
    pub fn new(mesh: &TriMesh, topo: &Topology, params: HeatParams) -> Result<Self> {
        params.validate()?;
        let it = IntrinsicTriangulation::delaunay(mesh, topo)?;
        let (stiffness, mass) = it.cotan_laplacian();
        if let Some(v) = mass.iter().position(|&m| m.is_nan() || m <= 0.0) {
            return Err(MeshError::IsolatedVertex { vertex: v });
        }
        let h = mesh_core::mesh::mean_edge_length(mesh.positions(), &topo.edges);
        let t = params.time_factor * h * h;
        let n = mesh.n_vertices();
        let mut heat = stiffness.clone();
        let mut poisson = stiffness.clone();
        {
            // M + t L.
            let (sym, val) = heat.parts_mut();
            for j in 0..n {
                for p in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                    val[p] *= t;
                    if sym.row_idx()[p] == j {
                        val[p] += mass[j];
                    }
                }
            }
        }
        // L is singular (constants on each component). Pin the first vertex of
        // each component: its row and column become the identity, which solves
        // the reduced, positive definite system exactly. A regularization
        // L + eps M would damp the smooth part of the solution instead: with
        // eps = 1e-10 max(L_ii / M_ii) the distances on TOSCA david0 came out 25%
        // short.
        let mut pinned = vec![u32::MAX; topo.n_components()];
        for (v, &c) in topo.component_of().iter().enumerate() {
            if pinned[c as usize] == u32::MAX {
                pinned[c as usize] = v as u32;
            }
        }
        let mut is_pinned = vec![false; n];
        for &p in &pinned {
            is_pinned[p as usize] = true;
        }
        {
            let (sym, val) = poisson.parts_mut();
            for j in 0..n {
                for p in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                    let i = sym.row_idx()[p];
                    if is_pinned[i] || is_pinned[j] {
                        val[p] = if i == j { 1.0 } else { 0.0 };
                    }
                }
            }
        }
        let heat = Cholesky::new(&heat)?;
        let poisson = Cholesky::new(&poisson)?;
        let nf = it.faces.len();
        let mut corners = Vec::with_capacity(nf);
        let mut grads = Vec::with_capacity(nf);
        let mut half_cot = Vec::with_capacity(nf);
        for l in &it.lengths {
            // p0 = (0, 0), p1 = (|p0 p1|, 0), p2 above the axis.
            let (l0, l1, l2) = (l[0], l[1], l[2]);
            let x = if l2 > 0.0 {
                (l1 * l1 - l0 * l0 + l2 * l2) / (2.0 * l2)
            } else {
                0.0
            };
            let y = (l1 * l1 - x * x).max(0.0).sqrt();
            let p = [[0.0, 0.0], [l2, 0.0], [x, y]];
            let area2 = l2 * y;
            let mut g = [[0.0; 2]; 3];
            let mut hc = [0.0; 3];
            if area2 > 0.0 {
                for k in 0..3 {
                    let (a, b) = (p[(k + 1) % 3], p[(k + 2) % 3]);
                    // N x e / (2A) with N = +z and e = b - a.
                    g[k] = [-(b[1] - a[1]) / area2, (b[0] - a[0]) / area2];
                    hc[k] = 0.5 * cot_from_lengths(l[k], l[(k + 1) % 3], l[(k + 2) % 3]);
                }
            }
            corners.push(p);
            grads.push(g);
            half_cot.push(hc);
        }
        let component_of = topo.component_of().to_vec();
        let mut component_area = vec![0.0; topo.n_components()];
        for (v, &c) in component_of.iter().enumerate() {
            component_area[c as usize] += mass[v];
        }
        Ok(Self {
            heat,
            poisson,
            faces: it.faces,
            corners,
            grads,
            half_cot,
            component_of,
            component_area,
            mass,
            pinned,
            mesh: mesh.clone(),
            flips: it.flips,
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
        // weight_sets[j][i]: the weights of source i of field j.
        let weight_sets: Vec<Vec<Vec<(u32, f64)>>> = sources
            .iter()
            .map(|s| {
                Ok(validated(&self.mesh, s)?
                    .iter()
                    .map(|p| vertex_weights(&self.mesh, p))
                    .collect())
            })
            .collect::<Result<_>>()?;
        // 1. Heat from the sources' indicator.
        let mut u = faer::Mat::<f64>::zeros(n, k);
        for (j, s) in weight_sets.iter().enumerate() {
            for &(v, w) in s.iter().flatten() {
                u[(v as usize, j)] += w;
            }
        }
        self.heat.solve_in_place(u.as_mut());
        // 2-3. Normalized gradient and its divergence.
        let mut div = faer::Mat::<f64>::zeros(n, k);
        for j in 0..k {
            for (f, t) in self.faces.iter().enumerate() {
                let g = &self.grads[f];
                let mut grad = [0.0; 2];
                for c in 0..3 {
                    let uc = u[(t[c] as usize, j)];
                    grad[0] += g[c][0] * uc;
                    grad[1] += g[c][1] * uc;
                }
                let l = (grad[0] * grad[0] + grad[1] * grad[1]).sqrt();
                if l.is_nan() || l <= 0.0 {
                    continue;
                }
                let x = [-grad[0] / l, -grad[1] / l];
                let dot = |e: [f64; 2]| e[0] * x[0] + e[1] * x[1];
                let p = &self.corners[f];
                let hc = &self.half_cot[f];
                // Integrated divergence at corner c:
                // 1/2 sum cot(theta_1) (e_1 . X) + cot(theta_2) (e_2 . X).
                for c in 0..3 {
                    let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
                    let e1 = [p[c1][0] - p[c][0], p[c1][1] - p[c][1]];
                    let e2 = [p[c2][0] - p[c][0], p[c2][1] - p[c][1]];
                    div[(t[c] as usize, j)] += hc[c2] * dot(e1) + hc[c1] * dot(e2);
                }
            }
            // L phi = -div needs a right-hand side summing to zero on each
            // component (the range of L). The discrete divergence of each face
            // sums to zero over its corners, so this removes rounding only,
            // spread in proportion to area (M 1).
            let mut sum = vec![0.0; self.component_area.len()];
            for v in 0..n {
                div[(v, j)] = -div[(v, j)];
                sum[self.component_of[v] as usize] += div[(v, j)];
            }
            for v in 0..n {
                let c = self.component_of[v] as usize;
                div[(v, j)] -= sum[c] * self.mass[v] / self.component_area[c];
            }
            for &p in &self.pinned {
                div[(p as usize, j)] = 0.0;
            }
        }
        self.poisson.solve_in_place(div.as_mut());
        // Shift: zero at the sources (on each component, the smallest value of
        // phi interpolated at a source).
        for (j, ws) in weight_sets.iter().enumerate() {
            let mut shift = vec![f64::INFINITY; self.component_area.len()];
            for w in ws {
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
