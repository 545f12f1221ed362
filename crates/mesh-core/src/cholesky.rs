//! Sparse Cholesky factorization, factored once and solved many times.
//!
//! A thin wrapper over faer's sparse `LL^T` (AMD ordering), letting faer choose
//! between its simplicial and supernodal variants. On surface meshes it picks the
//! simplicial one, and rightly: forcing the supernodal variant made the 8-column
//! solves of the k = 100 eigensolve on TOSCA david0 (52,565 vertices) 5.6 times
//! slower here (5.10 s against 0.91 s in total).

use crate::error::{MeshError, Result};
use crate::laplacian::SparseMatrix;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::{Conj, MatMut, Side};

/// A Cholesky factorization `A = L L^T` of a symmetric positive definite matrix.
#[derive(Debug)]
pub struct Cholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
}

impl Cholesky {
    /// Factor `a` (both triangles stored; the lower one is read).
    pub fn new(a: &SparseMatrix) -> Result<Self> {
        Self::with_threshold(a, SupernodalThreshold::AUTO)
    }

    fn with_threshold(a: &SparseMatrix, threshold: SupernodalThreshold) -> Result<Self> {
        let fail = |what: &str, e: &dyn std::fmt::Debug| MeshError::Factorization {
            reason: format!("{what}: {e:?}"),
        };
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: threshold,
            ..Default::default()
        };
        let symbolic =
            factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, params)
                .map_err(|e| fail("symbolic factorization", &e))?;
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
        Ok(Self { symbolic, values })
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

    fn solve_block(&self, rhs: MatMut<'_, f64>) {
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
    use crate::laplacian::{LaplacianKind, laplacian};
    use crate::shapes;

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
        let shifted = crate::laplacian::Operator {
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
            let mut rhs = faer::Mat::<f64>::from_fn(op.n(), 2, |i, _| b[i]);
            c.solve_in_place(rhs.as_mut());
            for i in 0..op.n() {
                assert!((rhs[(i, 0)] - x[i]).abs() < 1e-10);
                assert!((rhs[(i, 1)] - x[i]).abs() < 1e-10);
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
}
