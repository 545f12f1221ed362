//! The heat method (Crane, Weischedel & Wardetzky 2013).
//!
//! 1. Diffuse heat from the sources for a short time `t`:
//!    `(M + t L) u = u_0` (one backward Euler step; `L` the cotangent stiffness,
//!    `M` the lumped mass, `u_0` the indicator of the sources).
//! 2. Normalize its gradient per face: `X = -grad u / |grad u|`.
//! 3. Recover the distance from `L phi = -div X` (the integrated divergence at each
//!    vertex), and shift `phi` so that it vanishes at the sources.
//! 4. Scale `phi` so that the median of `|grad phi|` over the surface is 1 (the
//!    eikonal equation `|grad d| = 1` holds almost everywhere for a distance).
//!    Where the normalized field `X` turns at the scale of the mesh, its
//!    curl-free part found in step 3 is shorter than 1, and every distance comes
//!    out short by about the same factor; the median ignores the cut locus,
//!    where `|grad phi|` drops for a smoothed distance. `O(F)` per field.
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
//! ([`mesh_core::spectral::intrinsic`]), whose cotangent weights are all non-negative.
//! Gradients and divergences are computed in each intrinsic triangle's own plane,
//! from its edge lengths. Mean relative error against exact geodesics
//! (`cargo test -p geodesics --test exact_real -- --nocapture`):
//!
//! | mesh | plain cotangent, `L + eps M` | intrinsic Delaunay, `L + eps M` | intrinsic Delaunay, pinned | pinned, step 4 (default) |
//! |---|---|---|---|---|
//! | SHREC'10 dog0 (3 sources) | 18.8% | 1.26% | 1.21% | 1.30% |
//! | TOSCA david0 (2 sources) | 12.4% | 14.8% | 2.98% | 2.00% |
//!
//! Without step 4 the error on david0 was a systematic underestimate of 2-5%
//! that shrank with larger `t` (1.4% at `c = 2`); averaging Neumann and Dirichlet
//! heat flows at the boundary, as Crane et al. suggest, changed nothing there.
//! The scale of step 4 came out 1.037 and 1.031 on david0's two fields and
//! 1.012-1.016 on dog0's. Two other scales were tried: the least-squares fit of
//! `|grad phi|` to 1 (mean over faces weighted by area; dog0 1.47%, david0
//! 2.03%), and the median over faces counted alike (dog0 1.12%, david0 3.54%: on
//! david0 many small faces sit where the field is longer).

use crate::source::{Source, validated, vertex_weights};
use mesh_core::spectral::cholesky::Cholesky;
use mesh_core::spectral::intrinsic::IntrinsicTriangulation;
use mesh_core::{MeshError, Result, Topology, TriMesh};

/// Parameters of the heat method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeatParams {
    /// `t = time_factor * h^2`, `h` the mean edge length (default 1).
    pub time_factor: f64,
    /// Scale each recovered field so that the median of its gradient's length
    /// over the surface is 1, as it is for a distance (default true; step 4 of
    /// the module docs).
    pub eikonal_scale: bool,
}

impl Default for HeatParams {
    fn default() -> Self {
        Self {
            time_factor: 1.0,
            eikonal_scale: true,
        }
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

/// One intrinsic triangle, in the plane it is laid out in: what a gradient and
/// a divergence on it read, kept together.
#[derive(Clone, Copy, Debug)]
struct Face {
    corners: [u32; 3],
    /// The gradient of the hat function of corner `k`.
    grad: [[f64; 2]; 3],
    area: f64,
}

impl Face {
    /// The gradient of the linear interpolant of `f` (values at the vertices).
    #[inline]
    fn gradient(&self, f: &[f64]) -> [f64; 2] {
        let mut g = [0.0; 2];
        for (c, &v) in self.corners.iter().enumerate() {
            let x = f[v as usize];
            g[0] += self.grad[c][0] * x;
            g[1] += self.grad[c][1] * x;
        }
        g
    }

    /// `|grad f|` and the area, if `f` varies on the face.
    #[inline]
    fn gradient_length(&self, f: &[f64]) -> Option<(f64, f64)> {
        let g = self.gradient(f);
        let l = (g[0] * g[0] + g[1] * g[1]).sqrt();
        (l > 0.0 && l.is_finite() && self.area > 0.0).then_some((l, self.area))
    }
}

/// The heat method, factored for one mesh.
#[derive(Debug)]
pub struct HeatMethod {
    heat: Cholesky,
    poisson: Cholesky,
    /// The faces of the intrinsic Delaunay triangulation, each laid out in its
    /// own plane.
    faces: Vec<Face>,
    component_of: Vec<u32>,
    component_area: Vec<f64>,
    mass: Vec<f64>,
    pinned: Vec<u32>,
    mesh: TriMesh,
    eikonal_scale: bool,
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
        // The pinned entries keep their place in the pattern (as explicit
        // zeros), so both matrices share one ordering and symbolic analysis.
        let (heat, poisson) = Cholesky::pair(&heat, &poisson)?;
        let mut faces = Vec::with_capacity(it.faces.len());
        for (t, l) in it.faces.iter().zip(&it.lengths) {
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
            let mut grad = [[0.0; 2]; 3];
            if area2 > 0.0 {
                for k in 0..3 {
                    let (a, b) = (p[(k + 1) % 3], p[(k + 2) % 3]);
                    // N x e / (2A) with N = +z and e = b - a.
                    grad[k] = [-(b[1] - a[1]) / area2, (b[0] - a[0]) / area2];
                }
            }
            faces.push(Face {
                corners: *t,
                grad,
                area: 0.5 * area2,
            });
        }
        let component_of = topo.component_of().to_vec();
        let mut component_area = vec![0.0; topo.n_components()];
        for (v, &c) in component_of.iter().enumerate() {
            component_area[c as usize] += mass[v];
        }
        Ok(Self {
            heat,
            poisson,
            faces,
            component_of,
            component_area,
            mass,
            pinned,
            mesh: mesh.clone(),
            eikonal_scale: params.eikonal_scale,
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
        if out.len() != k {
            return Err(MeshError::SizeMismatch {
                what: "output rows",
                found: out.len(),
                expected: k,
            });
        }
        if let Some(row) = out.iter().find(|o| o.len() != n) {
            return Err(MeshError::SizeMismatch {
                what: "entries in an output row",
                found: row.len(),
                expected: n,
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
        // 1. Heat from the sources' indicator. Field j is column j of u (and
        // of phi), stored by columns.
        let mut u = vec![0.0; n * k];
        for (j, s) in weight_sets.iter().enumerate() {
            for &(v, w) in s.iter().flatten() {
                u[j * n + v as usize] += w;
            }
        }
        self.heat
            .solve_in_place(faer::MatMut::from_column_major_slice_mut(&mut u, n, k));
        // 2-3. The normalized gradient X = -grad u / |grad u| and the right-hand
        // side of L phi = -div X: at corner c of face f, the integrated divergence
        // is -A_f (grad lambda_c . X), so -div X gathers A_f (grad lambda_c . X).
        let mut phi = vec![0.0; n * k];
        for (u, rhs) in u.chunks_exact(n).zip(phi.chunks_exact_mut(n)) {
            for f in &self.faces {
                let g = f.gradient(u);
                let l = (g[0] * g[0] + g[1] * g[1]).sqrt();
                if l.is_nan() || l <= 0.0 {
                    continue;
                }
                let x = [-g[0] / l, -g[1] / l];
                for (c, &v) in f.corners.iter().enumerate() {
                    let gc = f.grad[c];
                    rhs[v as usize] += f.area * (gc[0] * x[0] + gc[1] * x[1]);
                }
            }
            // The right-hand side must sum to zero on each component (the range
            // of L). Each face's divergence sums to zero over its corners, so
            // this removes rounding only, spread in proportion to area (M 1).
            let mut sum = vec![0.0; self.component_area.len()];
            for v in 0..n {
                sum[self.component_of[v] as usize] += rhs[v];
            }
            for v in 0..n {
                let c = self.component_of[v] as usize;
                rhs[v] -= sum[c] * self.mass[v] / self.component_area[c];
            }
            for &p in &self.pinned {
                rhs[p as usize] = 0.0;
            }
        }
        self.poisson
            .solve_in_place(faer::MatMut::from_column_major_slice_mut(&mut phi, n, k));
        // 4. The eikonal scale.
        if self.eikonal_scale {
            let mut lengths = Vec::with_capacity(self.faces.len());
            for phi in phi.chunks_exact_mut(n) {
                let alpha = self.eikonal_factor(phi, &mut lengths);
                for x in phi.iter_mut() {
                    *x *= alpha;
                }
            }
        }
        // Shift: zero at the sources (on each component, the smallest value of
        // phi interpolated at a source).
        for (j, ws) in weight_sets.iter().enumerate() {
            let mut shift = vec![f64::INFINITY; self.component_area.len()];
            for w in ws {
                let c = self.component_of[w[0].0 as usize] as usize;
                let at: f64 = w.iter().map(|&(v, a)| a * phi[j * n + v as usize]).sum();
                shift[c] = shift[c].min(at);
            }
            for v in 0..n {
                let c = self.component_of[v] as usize;
                out[j][v] = if shift[c].is_finite() {
                    (phi[j * n + v] - shift[c]).max(0.0)
                } else {
                    f64::INFINITY
                };
            }
        }
        Ok(())
    }

    /// Step 4: `1 / median |grad phi|`, the median taken over the surface (each
    /// face weighted by its area) on the faces where `phi` varies; 1 if it varies
    /// nowhere. `lengths` is scratch space.
    ///
    /// The median is that of every `s`-th face, `s` chosen so that about
    /// `EIKONAL_SAMPLES` faces are read: its relative spread is then about
    /// `1e-3` (the spread of `|grad phi|` is about 0.1), against errors of 1-2%
    /// in the distances. On david0 (105k faces, every 6th read) the error moved
    /// from 2.005% to 1.999%, and the step took 0.64 ms instead of 2.5 ms.
    /// Runs of 64 consecutive faces instead of single faces saved 0.1 ms but
    /// moved the error to 2.17%: neighbouring faces tell little new.
    fn eikonal_factor(&self, phi: &[f64], lengths: &mut Vec<(f64, f64)>) -> f64 {
        let stride = (self.faces.len() / EIKONAL_SAMPLES).max(1);
        lengths.clear();
        lengths.extend(
            self.faces
                .iter()
                .step_by(stride)
                .filter_map(|f| f.gradient_length(phi)),
        );
        match weighted_median(lengths) {
            Some(m) => 1.0 / m,
            None => 1.0,
        }
    }
}

/// Faces read by step 4 (at least; all of them on smaller meshes).
const EIKONAL_SAMPLES: usize = 16_384;

/// The value `x` of `(x, w)` pairs at which the weights of the smaller values
/// reach half the total (expected linear time; reorders `items`).
fn weighted_median(items: &mut [(f64, f64)]) -> Option<f64> {
    let total: f64 = items.iter().map(|p| p.1).sum();
    let mut rest = 0.5 * total;
    let mut slice = items;
    while !slice.is_empty() {
        let mid = slice.len() / 2;
        let (left, pivot, right) = slice.select_nth_unstable_by(mid, |a, b| a.0.total_cmp(&b.0));
        let below: f64 = left.iter().map(|p| p.1).sum();
        if below > rest {
            slice = left;
        } else if below + pivot.1 >= rest {
            return Some(pivot.0);
        } else {
            rest -= below + pivot.1;
            slice = right;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_median_splits_the_weight_in_half() {
        // Weights 1, 1, 5, 1 on values 4, 1, 3, 2: half of 8 is reached at 3.
        let mut v = vec![(4.0, 1.0), (1.0, 1.0), (3.0, 5.0), (2.0, 1.0)];
        assert_eq!(weighted_median(&mut v), Some(3.0));
        // Equal weights: the lower median.
        let mut v: Vec<(f64, f64)> = (0..101).rev().map(|i| (i as f64, 1.0)).collect();
        assert_eq!(weighted_median(&mut v), Some(50.0));
        assert_eq!(weighted_median(&mut []), None);
    }

    #[test]
    fn eikonal_scale_is_a_global_factor() {
        let m = mesh_core::shapes::icosphere(3, 1.0);
        let t = m.topology();
        let on = HeatMethod::new(&m, &t, HeatParams::default()).unwrap();
        let off = HeatParams {
            eikonal_scale: false,
            ..HeatParams::default()
        };
        let off = HeatMethod::new(&m, &t, off).unwrap();
        let n = m.n_vertices();
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        on.distances(&[Source::Vertex(7)], &mut a).unwrap();
        off.distances(&[Source::Vertex(7)], &mut b).unwrap();
        let ratio = a[300] / b[300];
        assert!(
            (ratio - 1.0).abs() > 1e-4 && (ratio - 1.0).abs() < 0.05,
            "{ratio}"
        );
        for v in 0..n {
            assert!((a[v] - ratio * b[v]).abs() <= 1e-9 * (1.0 + a[v]), "{v}");
        }
    }
}
