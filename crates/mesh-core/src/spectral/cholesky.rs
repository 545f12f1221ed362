//! Sparse Cholesky factorization, factored once and solved many times.
//!
//! A thin wrapper over faer's sparse `LL^T` (AMD ordering), letting faer choose
//! between its simplicial and supernodal variants. On surface meshes it picks the
//! simplicial one, which solves the eigensolver's blocks faster there (measured
//! in `docs/performance.md`, "Eigenpairs").

use crate::error::{MeshError, Result};
use crate::spectral::sparse::SparseMatrix;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::reborrow::ReborrowMut;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::{Conj, MatMut, Side};
use std::sync::Arc;

/// A Cholesky factorization `A = L L^T` of a symmetric positive definite matrix.
#[derive(Debug)]
pub struct Cholesky {
    /// Shared by the two factors of [`Cholesky::pair`].
    symbolic: Arc<SymbolicCholesky<usize>>,
    values: Vec<f64>,
    /// For a simplicial factor: its rows, so that both triangular solves read
    /// memory in order (gathers) instead of scattering.
    rows: Option<RowFactor>,
}

/// The simplicial factor `L` by rows (off-diagonal part) and by columns, with
/// its diagonal and the fill-reducing permutation.
#[derive(Debug)]
struct RowFactor {
    /// `P b` is `b[perm[i]]`.
    perm: Vec<usize>,
    /// `1 / L_ii`.
    inv_diag: Vec<f64>,
    row_ptr: Vec<usize>,
    /// Column indices (32 bits: a quarter less memory read per entry).
    row_col: Vec<u32>,
    row_val: Vec<f64>,
    col_ptr: Vec<usize>,
    col_row: Vec<u32>,
    col_val: Vec<f64>,
}

impl RowFactor {
    fn build(symbolic: &SymbolicCholesky<usize>, values: &[f64]) -> Option<Self> {
        let SymbolicCholeskyRaw::Simplicial(s) = symbolic.raw() else {
            return None;
        };
        let n = s.nrows();
        let cp = s.col_ptr();
        let ri = s.row_idx();
        let perm = match symbolic.perm() {
            Some(p) => p.arrays().0.to_vec(),
            None => (0..n).collect(),
        };
        let mut diag = vec![0.0; n];
        let mut count = vec![0usize; n + 1];
        let (mut col_ptr, mut col_row, mut col_val) = (vec![0usize], Vec::new(), Vec::new());
        for j in 0..n {
            for p in cp[j]..cp[j + 1] {
                let i = ri[p];
                if i == j {
                    diag[j] = values[p];
                } else if i > j && i <= u32::MAX as usize {
                    count[i + 1] += 1;
                    col_row.push(i as u32);
                    col_val.push(values[p]);
                } else {
                    return None;
                }
            }
            col_ptr.push(col_row.len());
        }
        if diag.iter().any(|d: &f64| d.is_nan() || *d == 0.0) {
            return None;
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let row_ptr = count.clone();
        let mut fill = count;
        let mut row_col = vec![0u32; col_row.len()];
        let mut row_val = vec![0.0; col_row.len()];
        for j in 0..n {
            for p in col_ptr[j]..col_ptr[j + 1] {
                let i = col_row[p] as usize;
                row_col[fill[i]] = j as u32;
                row_val[fill[i]] = col_val[p];
                fill[i] += 1;
            }
        }
        Some(Self {
            perm,
            inv_diag: diag.iter().map(|d| 1.0 / d).collect(),
            row_ptr,
            row_col,
            row_val,
            col_ptr,
            col_row,
            col_val,
        })
    }

    /// Solve `P^T L L^T P x = b` for one column in place.
    fn solve(&self, b: &mut [f64], y: &mut [f64]) {
        let n = self.inv_diag.len();
        for i in 0..n {
            y[i] = b[self.perm[i]];
        }
        // L z = y, row by row.
        for i in 0..n {
            let (a, b) = (self.row_ptr[i], self.row_ptr[i + 1]);
            let s = y[i] - dot(&self.row_val[a..b], &self.row_col[a..b], y);
            y[i] = s * self.inv_diag[i];
        }
        // L^T w = z, column by column from the last.
        for j in (0..n).rev() {
            let (a, b) = (self.col_ptr[j], self.col_ptr[j + 1]);
            let s = y[j] - dot(&self.col_val[a..b], &self.col_row[a..b], y);
            y[j] = s * self.inv_diag[j];
        }
        for i in 0..n {
            b[self.perm[i]] = y[i];
        }
    }
}

/// `sum_p val[p] y[idx[p]]`, in four running sums: one sum would make each
/// product wait for the previous addition.
#[inline]
fn dot(val: &[f64], idx: &[u32], y: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let (v4, vr) = val.split_at(val.len() / 4 * 4);
    let (i4, ir) = idx.split_at(v4.len());
    for (v, i) in v4.chunks_exact(4).zip(i4.chunks_exact(4)) {
        for k in 0..4 {
            s[k] += v[k] * y[i[k] as usize];
        }
    }
    let mut t = (s[0] + s[1]) + (s[2] + s[3]);
    for (v, i) in vr.iter().zip(ir) {
        t += v * y[*i as usize];
    }
    t
}

fn fail(what: &str, e: &dyn std::fmt::Debug) -> MeshError {
    MeshError::Factorization {
        reason: format!("{what}: {e:?}"),
    }
}

impl Cholesky {
    /// Factor `a` (both triangles stored; the lower one is read).
    pub fn new(a: &SparseMatrix) -> Result<Self> {
        Self::with_threshold(a, SupernodalThreshold::AUTO)
    }

    /// Factor two matrices with the same sparsity pattern (as `M + t L` and
    /// `L` of one mesh): the ordering and symbolic analysis are done once, the
    /// two numeric factorizations side by side on the thread pool.
    pub fn pair(a: &SparseMatrix, b: &SparseMatrix) -> Result<(Self, Self)> {
        let same = a.nrows() == b.nrows()
            && a.symbolic().col_ptr() == b.symbolic().col_ptr()
            && a.symbolic().row_idx() == b.symbolic().row_idx();
        if !same {
            return Err(MeshError::PatternMismatch {
                what: "Cholesky::pair",
            });
        }
        let symbolic = Arc::new(Self::analyse(a, SupernodalThreshold::AUTO)?);
        let (fa, fb) = rayon::join(
            || Self::numeric(Arc::clone(&symbolic), a),
            || Self::numeric(Arc::clone(&symbolic), b),
        );
        Ok((fa?, fb?))
    }

    fn analyse(
        a: &SparseMatrix,
        threshold: SupernodalThreshold,
    ) -> Result<SymbolicCholesky<usize>> {
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: threshold,
            ..Default::default()
        };
        factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, params)
            .map_err(|e| fail("symbolic factorization", &e))
    }

    fn with_threshold(a: &SparseMatrix, threshold: SupernodalThreshold) -> Result<Self> {
        Self::numeric(Arc::new(Self::analyse(a, threshold)?), a)
    }

    fn numeric(symbolic: Arc<SymbolicCholesky<usize>>, a: &SparseMatrix) -> Result<Self> {
        let mut values = vec![0.0; symbolic.len_val()];
        let par = faer::get_global_parallelism();
        let mut mem = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|e| fail("workspace", &e))?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| fail("the matrix is not positive definite", &e))?;
        let rows = RowFactor::build(&symbolic, &values);
        Ok(Self {
            symbolic,
            values,
            rows,
        })
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.symbolic.nrows()
    }

    /// Number of stored values of the factor.
    pub fn factor_nnz(&self) -> usize {
        self.values.len()
    }

    /// Solve `A X = B` in place (`rhs` holds `B` on entry, `X` on exit). The
    /// columns are split between the threads of the rayon pool: faer's simplicial
    /// triangular solves run on one thread.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        let threads = rayon::current_num_threads().max(1);
        if rhs.ncols() < 2 || threads == 1 {
            return self.solve_block(rhs);
        }
        let per = rhs.ncols().div_ceil(threads.min(rhs.ncols()));
        let mut parts = Vec::new();
        let mut rest = rhs;
        while rest.ncols() > 0 {
            let take = per.min(rest.ncols());
            let (head, tail) = rest.split_at_col_mut(take);
            parts.push(head);
            rest = tail;
        }
        use rayon::prelude::*;
        parts.into_par_iter().for_each(|p| self.solve_block(p));
    }

    fn solve_block(&self, mut rhs: MatMut<'_, f64>) {
        // One column: the row-wise gathers. Several: faer's blocked solve, which
        // reads the factor once for all of them (on the k = 100 eigensolve of
        // david0 the gathers column by column took 3.2 s against 2.4 s).
        if let Some(rf) = self.rows.as_ref().filter(|_| rhs.ncols() == 1) {
            let mut y = vec![0.0; rf.inv_diag.len()];
            for j in 0..rhs.ncols() {
                let col = rhs
                    .rb_mut()
                    .col_mut(j)
                    .try_as_col_major_mut()
                    .map(|c| c.as_slice_mut());
                match col {
                    Some(b) => rf.solve(b, &mut y),
                    None => {
                        let mut b: Vec<f64> = (0..rhs.nrows()).map(|i| rhs[(i, j)]).collect();
                        rf.solve(&mut b, &mut y);
                        for (i, v) in b.into_iter().enumerate() {
                            rhs[(i, j)] = v;
                        }
                    }
                }
            }
            return;
        }
        self.solve_block_faer(rhs);
    }

    fn solve_block_faer(&self, rhs: MatMut<'_, f64>) {
        let par = faer::get_global_parallelism();
        let mut mem = MemBuffer::new(
            self.symbolic
                .solve_in_place_scratch::<f64>(rhs.ncols(), par),
        );
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            par,
            MemStack::new(&mut mem),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::spectral::laplacian::{LaplacianKind, laplacian};

    #[test]
    fn solves_shifted_laplacian_in_both_variants() {
        let m = shapes::icosphere(3, 1.0);
        let t = m.topology();
        let op = laplacian(&m, &t, LaplacianKind::Cotan).unwrap();
        let mut a = op.stiffness.clone();
        let (sym, val) = a.parts_mut();
        for j in 0..op.n() {
            for p in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                if sym.row_idx()[p] == j {
                    val[p] += op.mass[j];
                }
            }
        }
        let x: Vec<f64> = (0..op.n()).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut b = vec![0.0; op.n()];
        let mut ax = vec![0.0; op.n()];
        let shifted = crate::spectral::laplacian::Operator {
            stiffness: a.clone(),
            ..op.clone()
        };
        shifted.apply_stiffness(&x, &mut ax);
        b.copy_from_slice(&ax);
        for th in [
            SupernodalThreshold::FORCE_SUPERNODAL,
            SupernodalThreshold::FORCE_SIMPLICIAL,
        ] {
            let c = Cholesky::with_threshold(&a, th).unwrap();
            // Two columns (faer's blocked solve) and one (the row-wise solve of a
            // simplicial factor).
            for cols in [2, 1] {
                let mut rhs = faer::Mat::<f64>::from_fn(op.n(), cols, |i, _| b[i]);
                c.solve_in_place(rhs.as_mut());
                for i in 0..op.n() {
                    for j in 0..cols {
                        assert!((rhs[(i, j)] - x[i]).abs() < 1e-10);
                    }
                }
            }
        }
        // A negative definite matrix is refused.
        let mut neg = a.clone();
        neg.val_mut().iter_mut().for_each(|v| *v = -*v);
        assert!(matches!(
            Cholesky::new(&neg),
            Err(MeshError::Factorization { .. })
        ));
    }

    #[test]
    fn a_pair_shares_its_analysis_and_solves_both() {
        let m = shapes::icosphere(3, 1.0);
        let t = m.topology();
        let op = laplacian(&m, &t, LaplacianKind::Cotan).unwrap();
        // A = L + M and B = L + 2 M: one pattern, two matrices.
        let shifted = |s: f64| {
            let mut a = op.stiffness.clone();
            let (sym, val) = a.parts_mut();
            for j in 0..op.n() {
                for p in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                    if sym.row_idx()[p] == j {
                        val[p] += s * op.mass[j];
                    }
                }
            }
            a
        };
        let (a, b) = (shifted(1.0), shifted(2.0));
        let (fa, fb) = Cholesky::pair(&a, &b).unwrap();
        let x: Vec<f64> = (0..op.n()).map(|i| (i as f64 * 0.37).cos()).collect();
        for (f, s) in [(&fa, 1.0), (&fb, 2.0)] {
            // b = (L + s M) x, solved back to x.
            let mut rhs = vec![0.0; op.n()];
            op.apply_stiffness(&x, &mut rhs);
            for i in 0..op.n() {
                rhs[i] += s * op.mass[i] * x[i];
            }
            let mut rhs = faer::Mat::<f64>::from_fn(op.n(), 1, |i, _| rhs[i]);
            f.solve_in_place(rhs.as_mut());
            for i in 0..op.n() {
                assert!((rhs[(i, 0)] - x[i]).abs() < 1e-10, "s = {s}, row {i}");
            }
        }
        // Two patterns are refused.
        let other = laplacian(
            &shapes::icosphere(2, 1.0),
            &shapes::icosphere(2, 1.0).topology(),
            LaplacianKind::Cotan,
        )
        .unwrap()
        .stiffness;
        assert!(matches!(
            Cholesky::pair(&a, &other),
            Err(MeshError::PatternMismatch { .. })
        ));
    }
}
