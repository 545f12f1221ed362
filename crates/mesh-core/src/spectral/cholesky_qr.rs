//! Cholesky QR of a Lanczos block: `w = Q R` from the Gram matrix
//! `w^T w = R^T R` (Yamamoto, Nakatsukasa, Yanagisawa and Fukaya's
//! CholeskyQR2: twice, the second pass restoring orthogonality to working
//! precision). Two Gram products and two multiplications by a `b x b`
//! matrix instead of `b (b - 1)` column operations; for blocks that are
//! well conditioned only, as the orthogonalized Krylov blocks of
//! [`crate::spectral::lanczos`] almost always are.

use crate::spectral::tall_skinny::{gram, mul_right_in_place};
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Mat, MatMut, MatRef};

/// A block whose columns each keep at least this fraction of their norm against
/// the earlier ones (so its condition number is at most about its inverse) is
/// orthonormalized by Cholesky QR; below it, column by column.
const CHOLESKY_QR_RATIO: f64 = 1e-3;

/// The upper-triangular Cholesky factor `R` of a small symmetric `g = R^T R`,
/// or `None` if a pivot is not positive.
fn small_cholesky(g: MatRef<'_, f64>) -> Option<Mat<f64>> {
    let b = g.nrows();
    let mut r = Mat::<f64>::zeros(b, b);
    for j in 0..b {
        for i in 0..=j {
            let dot: f64 = (0..i).map(|p| r[(p, i)] * r[(p, j)]).sum();
            let x = g[(i, j)] - dot;
            if i == j {
                // Not positive, or NaN.
                if x.is_nan() || x <= 0.0 {
                    return None;
                }
                r[(j, j)] = x.sqrt();
            } else {
                r[(i, j)] = x / r[(i, i)];
            }
        }
    }
    Some(r)
}

/// The inverse of an upper-triangular matrix with a nonzero diagonal.
fn upper_inverse(r: MatRef<'_, f64>) -> Mat<f64> {
    let b = r.nrows();
    let mut inv = Mat::<f64>::zeros(b, b);
    for j in 0..b {
        inv[(j, j)] = 1.0 / r[(j, j)];
        for i in (0..j).rev() {
            let s: f64 = (i + 1..=j).map(|p| r[(i, p)] * inv[(p, j)]).sum();
            inv[(i, j)] = -s / r[(i, i)];
        }
    }
    inv
}

/// `w = Q R` in place (`Q = w R^-1`, then once more on `Q`), with `g` the
/// Gram matrix `w^T w` that the orthogonalization before has computed and
/// the coupling `R` written into `r`. Returns `false`, leaving `w`
/// untouched, when a column keeps less than [`CHOLESKY_QR_RATIO`] (times its
/// fraction `kept` from the orthogonalization against the basis) of its
/// norm against the earlier ones.
pub(crate) fn cholesky_qr2(
    mut w: MatMut<'_, f64>,
    mut r: MatMut<'_, f64>,
    kept: &[f64],
    g: MatRef<'_, f64>,
) -> bool {
    let b = w.ncols();
    let Some(r1) = small_cholesky(g) else {
        return false;
    };
    let independent = (0..b).all(|c| {
        let norm = g[(c, c)].sqrt();
        norm > 0.0 && kept.get(c).copied().unwrap_or(1.0) * r1[(c, c)] / norm >= CHOLESKY_QR_RATIO
    });
    if !independent {
        return false;
    }
    mul_right_in_place(w.rb_mut(), upper_inverse(r1.as_ref()).as_ref());
    let Some(r2) = small_cholesky(gram(w.rb()).as_ref()) else {
        // Not seen (the first pass leaves w orthonormal to about 1e-10):
        // undo it and let the caller orthonormalize column by column.
        mul_right_in_place(w, r1.as_ref());
        return false;
    };
    mul_right_in_place(w.rb_mut(), upper_inverse(r2.as_ref()).as_ref());
    r.copy_from(&r2 * &r1);
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::lanczos::tests::block;
    use crate::spectral::spectrum::orthogonality_error;

    #[test]
    fn factors_a_well_conditioned_block() {
        let w = block(3000, 8);
        let mut q = w.clone();
        let mut r = Mat::<f64>::zeros(8, 8);
        assert!(cholesky_qr2(
            q.as_mut(),
            r.as_mut(),
            &[1.0; 8],
            gram(w.as_ref()).as_ref()
        ));
        assert!(orthogonality_error(q.as_ref()) < 1e-14);
        assert!((&q * &r - &w).norm_max() < 1e-13);
        for i in 0..8 {
            assert!(r[(i, i)] > 0.0);
            for j in 0..i {
                assert_eq!(r[(i, j)], 0.0);
            }
        }
    }

    #[test]
    fn refuses_an_ill_conditioned_block_and_leaves_it_as_it_was() {
        // Column 5 nearly a copy of column 2: it keeps 1e-5 of its norm.
        let mut w = block(3000, 8);
        for i in 0..3000 {
            w[(i, 5)] = w[(i, 2)] + 1e-5 * w[(i, 5)];
        }
        let mut q = w.clone();
        let mut r = Mat::<f64>::zeros(8, 8);
        assert!(!cholesky_qr2(
            q.as_mut(),
            r.as_mut(),
            &[1.0; 8],
            gram(w.as_ref()).as_ref()
        ));
        assert_eq!(q, w, "a refused block is left as it was");
        // A block that the basis had already thinned (kept 1e-2 of its
        // norm) is refused at a milder dependence within it.
        let mut w = block(3000, 8);
        for i in 0..3000 {
            w[(i, 5)] = w[(i, 2)] + 0.05 * w[(i, 5)];
        }
        let g = gram(w.as_ref());
        let mut kept = [1.0; 8];
        assert!(cholesky_qr2(
            w.clone().as_mut(),
            r.as_mut(),
            &kept,
            g.as_ref()
        ));
        kept[5] = 1e-2;
        assert!(!cholesky_qr2(
            w.clone().as_mut(),
            r.as_mut(),
            &kept,
            g.as_ref()
        ));
    }
}
