//! The smallest eigenpairs of a Laplacian pencil `L x = lambda M x`.
//!
//! With `y = M^1/2 x` the pencil becomes the symmetric problem
//! `M^-1/2 L M^-1/2 y = lambda y`. Its smallest eigenvalues are the largest of the
//! shift-inverted operator
//!
//! `A = M^1/2 (L + s M)^-1 M^1/2`, whose eigenvalues are `theta = 1 / (lambda + s)`,
//!
//! with a small positive shift `s` that makes `L + s M` positive definite, so it
//! has a sparse Cholesky factorization (faer, computed once). The null space of
//! `L` (one constant vector per connected component, known exactly) is deflated:
//! `A` is applied between projections onto its orthogonal complement, and the null
//! vectors are returned with eigenvalue 0. The remaining eigenpairs come from a
//! thick-restart block Lanczos iteration ([`crate::spectral::lanczos`]). faer's
//! `partial_self_adjoint_eigen` is not used: its reorthogonalization loop can fail
//! to terminate (seen on an icosphere, whose spectrum has high multiplicities),
//! and it applies the operator one vector at a time. Meshes too small for a Krylov
//! basis are solved densely.
//!
//! Convergence: the Lanczos iteration stops when every wanted Ritz pair of `A`
//! has `||A y - theta y|| <= 1e-8 theta`. Every returned pair is then checked on
//! the original pencil: its backward error
//! `||L x - lambda M x||_{M^-1} / ||M^-1/2 L M^-1/2||` (the norm bounded by
//! Gershgorin's theorem) must be below [`SpectrumParams::tolerance`], or
//! [`MeshError::NotConverged`] is returned; so must the largest entry of
//! `X^T M X - I`, so that eigenvectors are `M`-orthonormal to that tolerance.
//! A Lanczos result that fails the check is computed once more to a Ritz
//! tolerance 100 times tighter before giving up.
//!
//! Cost: one sparse Cholesky factorization of the `n x n` Laplacian plus, per
//! Lanczos step, one pair of triangular solves and an orthogonalization against the
//! `O(k)` Krylov vectors; memory `O(nnz(chol) + n k)`.

use crate::error::{MeshError, Result};
use crate::spectral::cholesky::Cholesky;
use crate::spectral::lanczos::{
    FAST_REORTH_RATIO, LanczosParams, STRICT_REORTH_RATIO, SymmetricOperator, largest_eigenpairs,
};
use crate::spectral::laplacian::Operator;
use faer::reborrow::ReborrowMut;
use faer::{Mat, MatMut, MatRef, Side};

/// Parameters of [`eigenbasis`].
#[derive(Clone, Debug, PartialEq)]
pub struct SpectrumParams {
    /// Number of eigenpairs, smallest first (the null vectors included).
    pub k: usize,
    /// Largest accepted backward error of a returned pair (default `1e-8`).
    pub tolerance: f64,
    /// Lanczos restarts before giving up (default 200).
    pub max_restarts: usize,
    /// Meshes with at most this many vertices are solved densely (default 1000).
    pub dense_limit: usize,
}

impl SpectrumParams {
    /// The `k` smallest eigenpairs with default settings.
    pub fn new(k: usize) -> Self {
        Self {
            k,
            tolerance: 1e-8,
            max_restarts: 200,
            dense_limit: 1000,
        }
    }

    /// Check the parameters, naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        if self.k == 0 {
            return Err(MeshError::InvalidParameter {
                name: "k",
                reason: "at least one eigenpair must be requested".into(),
            });
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(MeshError::InvalidParameter {
                name: "tolerance",
                reason: format!("must lie in (0, 1), got {}", self.tolerance),
            });
        }
        if self.max_restarts == 0 {
            return Err(MeshError::InvalidParameter {
                name: "max_restarts",
                reason: "must be positive".into(),
            });
        }
        Ok(())
    }
}

/// Which solver produced an [`Eigenbasis`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solver {
    /// Dense symmetric eigendecomposition (small meshes).
    Dense,
    /// Shift-invert Lanczos on a sparse Cholesky factorization.
    ShiftInvertLanczos,
}

/// The `k` smallest eigenpairs of a pencil `(L, M)`.
#[derive(Clone, Debug)]
pub struct Eigenbasis {
    /// Eigenvalues, ascending.
    pub values: Vec<f64>,
    /// `n x k` eigenvectors, column `i` for `values[i]`, `M`-orthonormal.
    pub vectors: Mat<f64>,
    /// Largest backward error over the returned pairs.
    pub max_residual: f64,
    /// `max_ij |x_i^T M x_j - delta_ij|` over the returned vectors.
    pub orthogonality_error: f64,
    /// The solver used.
    pub solver: Solver,
}

impl Eigenbasis {
    /// Number of eigenpairs.
    pub fn k(&self) -> usize {
        self.values.len()
    }

    /// The larger of the two checks on the pencil, the backward error and the
    /// `M`-orthonormality (NaN if either is).
    pub fn worst(&self) -> f64 {
        if self.max_residual.is_nan() || self.orthogonality_error.is_nan() {
            f64::NAN
        } else {
            self.max_residual.max(self.orthogonality_error)
        }
    }

    /// Eigenvector `i` as a slice of length `n`.
    pub fn vector(&self, i: usize) -> &[f64] {
        col_slice(self.vectors.as_ref(), i)
    }
}

fn col_slice(m: MatRef<'_, f64>, j: usize) -> &[f64] {
    m.col(j)
        .try_as_col_major()
        .expect("faer owned matrices are column-major")
        .as_slice()
}

fn col_slice_mut(m: MatMut<'_, f64>, j: usize) -> &mut [f64] {
    m.col_mut(j)
        .try_as_col_major_mut()
        .expect("faer owned matrices are column-major")
        .as_slice_mut()
}

/// Compute the `params.k` smallest eigenpairs of `op`.
pub fn eigenbasis(op: &Operator, params: &SpectrumParams) -> Result<Eigenbasis> {
    eigenbasis_until(op, params, &crate::Cancel::never())
}

/// [`eigenbasis`], stopped with [`MeshError::Stopped`] once `cancel` says
/// so (checked at each block of the Lanczos iteration).
pub fn eigenbasis_until(
    op: &Operator,
    params: &SpectrumParams,
    cancel: &crate::Cancel,
) -> Result<Eigenbasis> {
    params.validate()?;
    let n = op.n();
    if params.k > n {
        return Err(MeshError::TooSmall {
            vertices: n,
            needed: params.k,
            purpose: "the eigenpairs requested",
        });
    }
    if let Some(v) = op.mass.iter().position(|&m| !(m > 0.0 && m.is_finite())) {
        return Err(MeshError::IsolatedVertex { vertex: v });
    }
    let nz = op.null_space.len().min(params.k);
    let kk = params.k - nz;
    let krylov = lanczos_params(kk, params, RITZ_TOLERANCE);
    let krylov = krylov.max_basis + 3 * krylov.block;
    let solve = |ritz_tolerance: f64| -> Result<Eigenbasis> {
        let (values, vectors, solver) = if kk == 0 {
            (Vec::new(), Mat::zeros(n, 0), Solver::Dense)
        } else if n <= params.dense_limit.max(krylov) {
            let (v, x) = dense(op, kk, nz)?;
            (v, x, Solver::Dense)
        } else {
            let (v, x) = shift_invert(op, kk, params, ritz_tolerance, cancel)?;
            (v, x, Solver::ShiftInvertLanczos)
        };
        Ok(assemble(op, nz, &values, vectors.as_ref(), solver))
    };
    let mut basis = solve(RITZ_TOLERANCE)?;
    // The Ritz residuals of the shift-inverted operator bound the pencil's
    // backward error only loosely; when they pass and it does not (seen at
    // 1.1e-8 and 2.6e-8 on two resampled creatures, k = 100), the iteration
    // is run again to a tighter Ritz tolerance (it then gave 8e-13).
    let fails = |b: &Eigenbasis| b.worst().is_nan() || b.worst() > params.tolerance;
    if basis.solver == Solver::ShiftInvertLanczos && fails(&basis) {
        basis = solve(RITZ_TOLERANCE * RETRY_FACTOR)?;
    }
    let worst = basis.worst();
    if fails(&basis) {
        return Err(MeshError::NotConverged {
            iterations: params.max_restarts,
            residual: worst,
        });
    }
    Ok(basis)
}

/// Ritz tolerance of the Lanczos iteration: `||A y - theta y|| <= tol theta`.
const RITZ_TOLERANCE: f64 = 1e-8;
/// The tighter Ritz tolerance of the second attempt, relative to the first.
const RETRY_FACTOR: f64 = 1e-2;

/// The eigenbasis from the null vectors and the computed pairs (ascending),
/// with its residual and orthogonality checked on the pencil.
fn assemble(
    op: &Operator,
    nz: usize,
    values: &[f64],
    vectors: MatRef<'_, f64>,
    solver: Solver,
) -> Eigenbasis {
    let n = op.n();
    let kk = values.len();
    // Null vectors first (eigenvalue 0), then the computed pairs, ascending.
    let mut all = Mat::<f64>::zeros(n, nz + kk);
    let mut vals = Vec::with_capacity(nz + kk);
    for (j, z) in op.null_space.iter().take(nz).enumerate() {
        col_slice_mut(all.as_mut(), j).copy_from_slice(z);
        vals.push(0.0);
    }
    let mut order: Vec<usize> = (0..kk).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    for (j, &i) in order.iter().enumerate() {
        all.as_mut().col_mut(nz + j).copy_from(vectors.col(i));
        vals.push(values[i]);
    }
    let max_residual = max_relative_residual(op, &vals, all.as_ref());
    let orthogonality_error = m_orthogonality_error(op, all.as_ref());
    Eigenbasis {
        values: vals,
        vectors: all,
        max_residual,
        orthogonality_error,
        solver,
    }
}

/// `max_ij |G_ij - delta_ij|` of a Gram matrix (infinite if any entry is NaN).
fn identity_error(g: MatRef<'_, f64>) -> f64 {
    let mut worst = 0.0f64;
    for j in 0..g.ncols() {
        for i in 0..g.nrows() {
            let want = if i == j { 1.0 } else { 0.0 };
            let e = (g[(i, j)] - want).abs();
            if e.is_nan() {
                return f64::INFINITY;
            }
            worst = worst.max(e);
        }
    }
    worst
}

/// `max_ij |y_i^T y_j - delta_ij|`.
pub(crate) fn orthogonality_error(y: MatRef<'_, f64>) -> f64 {
    identity_error((y.transpose() * y).as_ref())
}

/// `max_ij |x_i^T M x_j - delta_ij|`.
fn m_orthogonality_error(op: &Operator, x: MatRef<'_, f64>) -> f64 {
    let mx = Mat::<f64>::from_fn(x.nrows(), x.ncols(), |i, j| op.mass[i] * x[(i, j)]);
    identity_error((x.transpose() * &mx).as_ref())
}

/// Gershgorin bound on the largest eigenvalue of `M^-1/2 L M^-1/2`:
/// `max_i sum_j |L_ij| / sqrt(M_i M_j)`.
pub fn spectral_radius_bound(op: &Operator) -> f64 {
    let l = op.stiffness.as_ref();
    let cp = l.symbolic().col_ptr();
    let ri = l.symbolic().row_idx();
    (0..op.n())
        .map(|j| {
            (cp[j]..cp[j + 1])
                .map(|p| l.val()[p].abs() / (op.mass[ri[p]] * op.mass[j]).sqrt())
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}

/// `max_i ||L x_i - lambda_i M x_i||_{M^-1} / ||M^-1/2 L M^-1/2||` (the norm
/// bounded by Gershgorin): the backward error of the computed pairs.
fn max_relative_residual(op: &Operator, vals: &[f64], x: MatRef<'_, f64>) -> f64 {
    let bound = spectral_radius_bound(op);
    let scale = if bound > 0.0 { bound } else { 1.0 };
    use rayon::prelude::*;
    let n = op.n();
    vals.par_iter()
        .enumerate()
        .map_init(
            || vec![0.0; n],
            |lx, (j, &l)| {
                let xj = col_slice(x, j);
                op.apply_stiffness(xj, lx);
                let r2: f64 = (0..n)
                    .map(|i| {
                        let r = lx[i] - l * op.mass[i] * xj[i];
                        r * r / op.mass[i]
                    })
                    .sum();
                let e = r2.sqrt() / scale;
                if e.is_nan() { f64::INFINITY } else { e }
            },
        )
        .reduce(|| 0.0, f64::max)
}

/// Dense solve of `M^-1/2 L M^-1/2`, returning the `kk` smallest pairs above the
/// `nz` null vectors.
fn dense(op: &Operator, kk: usize, nz: usize) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = op.n();
    let s: Vec<f64> = op.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    let mut a = Mat::<f64>::zeros(n, n);
    let l = op.stiffness.as_ref();
    let cp = l.symbolic().col_ptr();
    let ri = l.symbolic().row_idx();
    for j in 0..n {
        for p in cp[j]..cp[j + 1] {
            a[(ri[p], j)] += l.val()[p] * s[ri[p]] * s[j];
        }
    }
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| MeshError::NotConverged {
            iterations: 0,
            residual: f64::INFINITY,
        })?;
    let u = evd.U();
    let d = evd.S();
    let mut x = Mat::<f64>::zeros(n, kk);
    let mut vals = Vec::with_capacity(kk);
    // The nz smallest are the null space (already known exactly); skip them.
    for j in 0..kk {
        let src = nz + j;
        vals.push(d[src]);
        for i in 0..n {
            x[(i, j)] = u[(i, src)] * s[i];
        }
    }
    Ok((vals, x))
}

/// `A = M^1/2 (L + s M)^-1 M^1/2` on the complement of the null space.
struct ShiftInvert {
    llt: Cholesky,
    sqrt_m: Vec<f64>,
    /// Null vectors in `y` coordinates (`M^1/2 z`), orthonormal.
    null_y: Vec<Vec<f64>>,
}

impl SymmetricOperator for ShiftInvert {
    fn n(&self) -> usize {
        self.sqrt_m.len()
    }

    fn apply(&self, x: MatRef<'_, f64>, mut out: MatMut<'_, f64>) {
        out.copy_from(x);
        for j in 0..out.ncols() {
            let y = col_slice_mut(out.rb_mut(), j);
            y.iter_mut().zip(&self.sqrt_m).for_each(|(a, s)| *a *= s);
        }
        self.llt.solve_in_place(out.rb_mut());
        for j in 0..out.ncols() {
            let y = col_slice_mut(out.rb_mut(), j);
            y.iter_mut().zip(&self.sqrt_m).for_each(|(a, s)| *a *= s);
        }
    }

    fn project(&self, mut x: MatMut<'_, f64>) {
        for j in 0..x.ncols() {
            let y = col_slice_mut(x.rb_mut(), j);
            for z in &self.null_y {
                let c: f64 = z.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
                y.iter_mut().zip(z).for_each(|(a, b)| *a -= c * b);
            }
        }
    }
}

/// Block size and basis size for `kk` wanted pairs.
fn lanczos_params(kk: usize, params: &SpectrumParams, tolerance: f64) -> LanczosParams {
    // Block 8 and a basis of 2 kk: the fastest of the block sizes 8, 12, 16, 24 and
    // basis sizes 1.6 kk to 3 kk tried for k = 100 on TOSCA david0.
    let block = if kk >= 32 { 8 } else { 4 };
    LanczosParams {
        block,
        max_basis: (2 * kk).max(kk + 4 * block),
        tolerance,
        max_restarts: params.max_restarts,
        reorth: FAST_REORTH_RATIO,
    }
}

fn shift_invert(
    op: &Operator,
    kk: usize,
    params: &SpectrumParams,
    ritz_tolerance: f64,
    cancel: &crate::Cancel,
) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = op.n();
    // s = 1e-8 * max_i L_ii / M_ii: about 1e-8 of the largest eigenvalue, so
    // L + s M is positive definite with a condition number near 1e8.
    let mut shifted = op.stiffness.clone();
    let (sym, val) = shifted.parts_mut();
    let cp = sym.col_ptr();
    let ri = sym.row_idx();
    let diag: Vec<usize> = (0..n)
        .map(|j| {
            (cp[j]..cp[j + 1])
                .find(|&p| ri[p] == j)
                .unwrap_or(usize::MAX)
        })
        .collect();
    let ratio = (0..n)
        .filter(|&j| diag[j] != usize::MAX)
        .map(|j| val[diag[j]] / op.mass[j])
        .fold(0.0f64, f64::max);
    let s = 1e-8 * ratio;
    if !(s > 0.0 && s.is_finite()) || diag.contains(&usize::MAX) {
        return Err(MeshError::Factorization {
            reason: format!(
                "the Laplacian's diagonal gives no usable shift (max L_ii/M_ii = {ratio})"
            ),
        });
    }
    for j in 0..n {
        val[diag[j]] += s * op.mass[j];
    }
    let llt = Cholesky::new(&shifted)?;
    let sqrt_m: Vec<f64> = op.mass.iter().map(|m| m.sqrt()).collect();
    let null_y = op
        .null_space
        .iter()
        .map(|z| z.iter().zip(&sqrt_m).map(|(a, b)| a * b).collect())
        .collect();
    let a = ShiftInvert {
        llt,
        sqrt_m,
        null_y,
    };
    // The fast reorthogonalization first, with few restarts; if it does not
    // converge or loses orthogonality, the strict one.
    let fast = LanczosParams {
        max_restarts: params.max_restarts.min(20),
        ..lanczos_params(kk, params, ritz_tolerance)
    };
    let strict = LanczosParams {
        reorth: STRICT_REORTH_RATIO,
        ..lanczos_params(kk, params, ritz_tolerance)
    };
    let res = match largest_eigenpairs(&a, kk, &fast, cancel) {
        Ok(r) if orthogonality_error(r.vectors.as_ref()) <= 1e-10 => r,
        _ => largest_eigenpairs(&a, kk, &strict, cancel)?,
    };
    // lambda = 1/theta - s, x = M^-1/2 y.
    let vals: Vec<f64> = res.values.iter().map(|t| 1.0 / t - s).collect();
    let mut y = res.vectors;
    for j in 0..kk {
        let col = col_slice_mut(y.as_mut(), j);
        col.iter_mut().zip(&a.sqrt_m).for_each(|(v, sm)| *v /= sm);
    }
    Ok((vals, y))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::spectral::laplacian::{LaplacianKind, laplacian};

    fn check_orthonormal(op: &Operator, b: &Eigenbasis) {
        for i in 0..b.k() {
            for j in 0..b.k() {
                let d: f64 = (0..op.n())
                    .map(|v| b.vector(i)[v] * b.vector(j)[v] * op.mass[v])
                    .sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((d - want).abs() < 1e-8, "<x{i}, x{j}>_M = {d}");
            }
        }
    }

    #[test]
    fn dense_and_lanczos_agree_on_a_small_sphere() {
        let m = shapes::icosphere(3, 1.0);
        let t = m.topology();
        let op = laplacian(&m, &t, LaplacianKind::Cotan).unwrap();
        let mut p = SpectrumParams::new(16);
        let d = eigenbasis(&op, &p).unwrap();
        assert_eq!(d.solver, Solver::Dense);
        p.dense_limit = 0;
        let s = eigenbasis(&op, &p).unwrap();
        assert_eq!(s.solver, Solver::ShiftInvertLanczos);
        for (a, b) in d.values.iter().zip(&s.values) {
            assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()), "{a} vs {b}");
        }
        check_orthonormal(&op, &s);
        check_orthonormal(&op, &d);
        assert_eq!(s.values[0], 0.0);
    }

    #[test]
    fn rejects_too_many_pairs() {
        let m = shapes::tetrahedron();
        let t = m.topology();
        let op = laplacian(&m, &t, LaplacianKind::Cotan).unwrap();
        assert!(matches!(
            eigenbasis(&op, &SpectrumParams::new(5)),
            Err(MeshError::TooSmall {
                vertices: 4,
                needed: 5,
                ..
            })
        ));
        let b = eigenbasis(&op, &SpectrumParams::new(4)).unwrap();
        assert_eq!(b.k(), 4);
        assert!(matches!(
            eigenbasis(&op, &SpectrumParams::new(0)),
            Err(MeshError::InvalidParameter { name: "k", .. })
        ));
    }

    #[test]
    fn disconnected_mesh_has_one_zero_per_component() {
        let a = shapes::icosphere(2, 1.0);
        let mut p = a.positions().to_vec();
        let nv = p.len() as u32;
        p.extend(a.positions().iter().map(|q| [q[0] + 3.0, q[1], q[2]]));
        let mut f = a.faces().to_vec();
        f.extend(a.faces().iter().map(|t| t.map(|v| v + nv)));
        let m = crate::mesh::TriMesh::new(p, f).unwrap();
        let t = m.topology();
        let op = laplacian(&m, &t, LaplacianKind::Cotan).unwrap();
        let b = eigenbasis(&op, &SpectrumParams::new(8)).unwrap();
        assert_eq!(&b.values[..2], &[0.0, 0.0]);
        // Two copies of one sphere: every nonzero eigenvalue appears twice.
        assert!((b.values[2] - b.values[3]).abs() < 1e-9 * b.values[2]);
        assert!(b.values[2] > 1.0);
    }
}
