//! Thick-restart block Lanczos for the largest eigenpairs of a symmetric operator.
//!
//! The Krylov basis `V` grows a block of `b` vectors at a time: for the last block
//! `X`, `W = A X` is orthogonalized against all of `V` by block classical
//! Gram-Schmidt applied twice (CGS2, matrix-matrix products), then inside the
//! block by Cholesky QR (column by column when the block is ill-conditioned).
//! Full reorthogonalization keeps `T = V^T A V` exact, so the Rayleigh-Ritz
//! step is a dense symmetric eigenproblem on `T`. The residual of a Ritz pair
//! `(theta, V s)` is `||R s_last||`, with `R` the coupling to the next block.
//! When the wanted pairs have not converged, the best Ritz vectors are kept and
//! the basis grows again from the residual block (Wu & Simon's thick restart,
//! in block form). A block whose columns become linearly dependent (an
//! invariant subspace, common on symmetric shapes with repeated eigenvalues) is
//! completed with fresh pseudo-random directions, so the iteration never stalls.
//!
//! Blocks matter for speed: `A` is usually a pair of sparse triangular solves,
//! whose cost per vector falls sharply with several right-hand sides, and the
//! orthogonalization runs as matrix-matrix products.

use crate::error::{MeshError, Result};
use crate::spectral::cholesky_qr::cholesky_qr2;
use crate::spectral::tall_skinny::{at_b, gram, norms_of_gram, sub_a_b};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Side};

/// A symmetric operator on the orthogonal complement of a known subspace.
pub trait SymmetricOperator: Sync {
    /// Dimension.
    fn n(&self) -> usize;
    /// `out = A x`, column by column.
    fn apply(&self, x: MatRef<'_, f64>, out: MatMut<'_, f64>);
    /// Remove the components along the deflated subspace, in place.
    fn project(&self, x: MatMut<'_, f64>);
}

/// Settings of [`largest_eigenpairs`].
#[derive(Clone, Copy, Debug)]
pub struct LanczosParams {
    /// Block size.
    pub block: usize,
    /// Largest basis size (a multiple of `block` is used).
    pub max_basis: usize,
    /// Convergence: `||A y - theta y|| <= tolerance * theta`.
    pub tolerance: f64,
    /// Restarts before giving up.
    pub max_restarts: usize,
    /// Second-pass threshold of the reorthogonalization: [`FAST_REORTH_RATIO`]
    /// or [`STRICT_REORTH_RATIO`].
    pub reorth: f64,
}

/// Result of [`largest_eigenpairs`].
#[derive(Clone, Debug)]
pub struct LanczosResult {
    /// Ritz values, descending.
    pub values: Vec<f64>,
    /// Orthonormal Ritz vectors, one column each.
    pub vectors: Mat<f64>,
    /// Restarts used.
    pub restarts: usize,
    /// Applications of the operator (counted per vector).
    pub matvecs: usize,
}

fn pseudo_random(n: usize, seed: u64) -> impl Iterator<Item = f64> {
    (0..n as u64).map(move |i| {
        let mut z = i
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(seed.wrapping_mul(0xD1B5_4A32_D192_ED03));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    })
}

/// A second Gram-Schmidt pass runs when the first left less than this fraction
/// of a column's norm.
///
/// Kahan and Parlett's "twice is enough" threshold is 1/sqrt(2), which guarantees
/// orthogonality to working precision after two passes; on the shift-inverted
/// Laplacians here it forced a second pass on 48 of 49 block steps. One pass that
/// keeps a fraction `r` of the norm leaves the new vector orthogonal to the basis
/// to about `omega / r + eps / r` (with `omega` the basis's own loss). With 0.05
/// most second passes are skipped: `runner spectrum --k 100` on TOSCA david0 took
/// 2.43 s instead of 2.85 s, with the returned vectors orthogonal to 4e-14. The
/// loss can compound from step to step, and does on exact eigenvalue
/// multiplicities (the fast mode then fails to converge), so
/// [`crate::spectral::spectrum::eigenbasis`] checks the orthogonality of what it returns
/// and retries with the strict threshold if the check or the iteration fails.
pub const FAST_REORTH_RATIO: f64 = 0.05;

/// The strict "twice is enough" threshold.
pub const STRICT_REORTH_RATIO: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A column that keeps less than this fraction of its norm after
/// orthogonalization is numerically in the span of the basis: what is left is
/// rounding noise, and it is replaced by a fresh direction.
const DEPENDENT_RATIO: f64 = 1e-6;

/// Orthogonalize the columns of `w` against the (orthonormal) columns of `v`,
/// accumulating the coefficients into `h` (`v.ncols() x w.ncols()`), with a second
/// pass when a column kept less than `reorth` of its norm. Returns, per column,
/// the fraction of its norm that is left, and the Gram matrix `w^T w` of the
/// result (from which those norms come, and which Cholesky QR goes on with).
fn block_cgs2(
    v: MatRef<'_, f64>,
    mut w: MatMut<'_, f64>,
    mut h: MatMut<'_, f64>,
    reorth: f64,
) -> (Vec<f64>, Mat<f64>) {
    let before_gram = gram(w.rb());
    if v.ncols() == 0 {
        h.fill(0.0);
        return (vec![1.0; w.ncols()], before_gram);
    }
    let before = norms_of_gram(before_gram.as_ref());
    at_b(v, w.rb(), h.rb_mut());
    sub_a_b(w.rb_mut(), v, h.rb());
    let ratio = |g: &Mat<f64>| -> Vec<f64> {
        norms_of_gram(g.as_ref())
            .iter()
            .zip(&before)
            .map(|(a, b)| if *b > 0.0 { a / b } else { 0.0 })
            .collect()
    };
    let after = gram(w.rb());
    let kept = ratio(&after);
    if kept.iter().all(|&r| r >= reorth) {
        return (kept, after);
    }
    let mut h2 = Mat::<f64>::zeros(v.ncols(), w.ncols());
    at_b(v, w.rb(), h2.as_mut());
    sub_a_b(w.rb_mut(), v, h2.as_ref());
    h += &h2;
    let after = gram(w.rb());
    (ratio(&after), after)
}

use faer::reborrow::{Reborrow, ReborrowMut};

/// Orthonormalize the columns of `w` in place (already orthogonal to `v`), writing
/// the upper-triangular coupling into `r`: by [`cholesky_qr2`] when the block is
/// well conditioned (`g` is `w^T w`), else column by column. A column that
/// vanishes is replaced by a fresh direction orthogonal to `v` and the earlier
/// columns, with a zero row in `r`. `seed` makes the replacements reproducible.
fn orthonormalize_block(
    op: &dyn SymmetricOperator,
    v: MatRef<'_, f64>,
    mut w: MatMut<'_, f64>,
    mut r: MatMut<'_, f64>,
    kept: &[f64],
    g: MatRef<'_, f64>,
    seed: &mut u64,
) {
    if cholesky_qr2(w.rb_mut(), r.rb_mut(), kept, g) {
        return;
    }
    let b = w.ncols();
    let n = w.nrows();
    r.fill(0.0);
    for c in 0..b {
        let before = w.rb().col(c).norm_l2();
        for _pass in 0..2 {
            for p in 0..c {
                let d = w.rb().col(p).transpose() * w.rb().col(c);
                r[(p, c)] += d;
                let (wp, mut wc) = w.rb_mut().two_cols_mut(p, c);
                wc += faer::Scale(-d) * wp.rb();
            }
        }
        let nrm = w.rb().col(c).norm_l2();
        let total =
            kept.get(c).copied().unwrap_or(1.0) * if before > 0.0 { nrm / before } else { 0.0 };
        if total >= DEPENDENT_RATIO && nrm > 0.0 {
            r[(c, c)] = nrm;
            let mut col = w.rb_mut().col_mut(c);
            col *= faer::Scale(1.0 / nrm);
        } else {
            // Breakdown: a new direction, orthogonal to everything so far.
            for p in 0..c {
                r[(p, c)] = 0.0;
            }
            let mut fresh = Mat::<f64>::zeros(n, 1);
            *seed += 1;
            for (i, x) in pseudo_random(n, *seed).enumerate() {
                fresh[(i, 0)] = x;
            }
            op.project(fresh.as_mut());
            let mut hh = Mat::<f64>::zeros(v.ncols(), 1);
            block_cgs2(v, fresh.as_mut(), hh.as_mut(), STRICT_REORTH_RATIO);
            let mut hh = Mat::<f64>::zeros(c, 1);
            block_cgs2(
                w.rb().get(.., 0..c),
                fresh.as_mut(),
                hh.as_mut(),
                STRICT_REORTH_RATIO,
            );
            let nf = fresh.as_ref().col(0).norm_l2();
            let mut col = w.rb_mut().col_mut(c);
            col.copy_from(fresh.as_ref().col(0));
            col *= faer::Scale(1.0 / nf);
        }
    }
}

/// Unwanted Ritz vectors kept at a restart: 30% of the spare basis (0.3 beat 0.2
/// and 0.5 for k = 100 on TOSCA david0), at least one block.
fn keep_extra(m: usize, nev: usize, b: usize) -> usize {
    ((m - nev) * 3 / 10).max(b)
}

/// The `nev` largest eigenpairs of a symmetric positive semidefinite operator.
/// `cancel` is checked before each block of the basis is expanded.
pub fn largest_eigenpairs(
    op: &dyn SymmetricOperator,
    nev: usize,
    params: &LanczosParams,
    cancel: &crate::Cancel,
) -> Result<LanczosResult> {
    let n = op.n();
    let b = params.block.max(1);
    let par = faer::get_global_parallelism();
    // Basis size: a multiple of b, room for nev plus at least two blocks.
    let m = params.max_basis.max(nev + 2 * b).div_ceil(b) * b;
    if m + b > n {
        return Err(MeshError::TooSmall {
            vertices: n,
            needed: m + b,
            purpose: "the Krylov basis",
        });
    }
    let mut v = Mat::<f64>::zeros(n, m + b);
    let mut t = Mat::<f64>::zeros(m + b, m + b);
    let mut seed = 0u64;
    // Start block.
    {
        let mut x = v.as_mut().get_mut(.., 0..b);
        for c in 0..b {
            for (i, val) in pseudo_random(n, 1000 + c as u64).enumerate() {
                x[(i, c)] = val;
            }
        }
        op.project(x.rb_mut());
        let mut r = Mat::<f64>::zeros(b, b);
        let empty = Mat::<f64>::zeros(n, 0);
        let g = gram(x.rb());
        orthonormalize_block(
            op,
            empty.as_ref(),
            x,
            r.as_mut(),
            &[],
            g.as_ref(),
            &mut seed,
        );
    }
    let mut cur = b; // columns of V filled
    let mut matvecs = 0usize;
    let mut w = Mat::<f64>::zeros(n, b);
    let mut r = Mat::<f64>::zeros(b, b);
    let mut worst = f64::INFINITY;
    // The Ritz vectors of a restart, allocated once: a fresh matrix per
    // restart is tens of megabytes of pages to fault in and zero.
    let mut ritz = Mat::<f64>::zeros(n, m);
    for restart in 0..=params.max_restarts {
        // Expand the basis to m columns (plus the residual block at m..m+b).
        while cur <= m {
            cancel.check()?;
            let c0 = cur - b;
            op.apply(v.as_ref().get(.., c0..cur), w.as_mut());
            matvecs += b;
            op.project(w.as_mut());
            let mut h = Mat::<f64>::zeros(cur, b);
            let (kept, g) = block_cgs2(
                v.as_ref().get(.., 0..cur),
                w.as_mut(),
                h.as_mut(),
                params.reorth,
            );
            for i in 0..cur {
                for j in 0..b {
                    t[(i, c0 + j)] = h[(i, j)];
                    t[(c0 + j, i)] = h[(i, j)];
                }
            }
            orthonormalize_block(
                op,
                v.as_ref().get(.., 0..cur),
                w.as_mut(),
                r.as_mut(),
                &kept,
                g.as_ref(),
                &mut seed,
            );
            if cur == m {
                v.as_mut().get_mut(.., m..m + b).copy_from(w.as_ref());
                break;
            }
            v.as_mut().get_mut(.., cur..cur + b).copy_from(w.as_ref());
            for i in 0..b {
                for j in 0..b {
                    t[(cur + i, c0 + j)] = r[(i, j)];
                    t[(c0 + j, cur + i)] = r[(i, j)];
                }
            }
            cur += b;
        }
        // Rayleigh-Ritz on T = V^T A V (m x m).
        let tm = t.as_ref().get(0..m, 0..m).to_owned();
        let evd = tm
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| MeshError::NotConverged {
                iterations: restart,
                residual: f64::INFINITY,
            })?;
        let s = evd.U();
        let theta = evd.S();
        // Descending order.
        let order: Vec<usize> = (0..m).rev().collect();
        // Residual of Ritz pair i: || R * S[m-b..m, i] ||.
        let resid = |i: usize| -> f64 {
            let mut acc = 0.0;
            for a in 0..b {
                let mut x = 0.0;
                for c in 0..b {
                    x += r[(a, c)] * s[(m - b + c, i)];
                }
                acc += x * x;
            }
            acc.sqrt()
        };
        worst = 0.0;
        let mut all = true;
        for &i in order.iter().take(nev) {
            let rel = resid(i) / theta[i].abs().max(f64::MIN_POSITIVE);
            worst = worst.max(rel);
            if rel > params.tolerance {
                all = false;
            }
        }
        // Keep about half of the unwanted Ritz vectors too; m - keep must be a
        // multiple of b so that the next expansion ends exactly at m.
        let keep = if all {
            nev
        } else {
            let want = (nev + keep_extra(m, nev, b)).min(m - b);
            m - b * ((m - want) / b)
        };
        let mut sk = Mat::<f64>::zeros(m, keep);
        for (j, &i) in order.iter().take(keep).enumerate() {
            sk.as_mut().col_mut(j).copy_from(s.col(i));
        }
        matmul(
            ritz.as_mut().get_mut(.., 0..keep),
            Accum::Replace,
            v.as_ref().get(.., 0..m),
            sk.as_ref(),
            1.0,
            par,
        );
        if all {
            return Ok(LanczosResult {
                values: order.iter().take(nev).map(|&i| theta[i]).collect(),
                vectors: ritz.as_ref().get(.., 0..keep).to_owned(),
                restarts: restart,
                matvecs,
            });
        }
        // Thick restart: [Ritz vectors | residual block], T = diag(theta) + coupling.
        let resid_block = v.as_ref().get(.., m..m + b).to_owned();
        v.as_mut()
            .get_mut(.., 0..keep)
            .copy_from(ritz.as_ref().get(.., 0..keep));
        v.as_mut()
            .get_mut(.., keep..keep + b)
            .copy_from(resid_block.as_ref());
        t.fill(0.0);
        for (j, &i) in order.iter().take(keep).enumerate() {
            t[(j, j)] = theta[i];
            for a in 0..b {
                let mut x = 0.0;
                for c in 0..b {
                    x += r[(a, c)] * s[(m - b + c, i)];
                }
                t[(keep + a, j)] = x;
                t[(j, keep + a)] = x;
            }
        }
        cur = keep + b;
    }
    Err(MeshError::NotConverged {
        iterations: params.max_restarts,
        residual: worst,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::spectral::spectrum::orthogonality_error;

    /// A diagonal operator with chosen eigenvalues (and repeated ones).
    struct Diag(Vec<f64>);
    impl SymmetricOperator for Diag {
        fn n(&self) -> usize {
            self.0.len()
        }
        fn apply(&self, x: MatRef<'_, f64>, mut out: MatMut<'_, f64>) {
            for j in 0..x.ncols() {
                for i in 0..x.nrows() {
                    out[(i, j)] = self.0[i] * x[(i, j)];
                }
            }
        }
        fn project(&self, _x: MatMut<'_, f64>) {}
    }

    /// A block of pseudo-random columns.
    pub(crate) fn block(n: usize, b: usize) -> Mat<f64> {
        let mut w = Mat::<f64>::zeros(n, b);
        for c in 0..b {
            for (i, x) in pseudo_random(n, 7 + c as u64).enumerate() {
                w[(i, c)] = x;
            }
        }
        w
    }

    #[test]
    fn an_ill_conditioned_block_comes_out_orthonormal_column_by_column() {
        // Column 5 close to column 2, in a block that the basis had already
        // thinned (it kept 1e-2 of its norm): Cholesky QR refuses it.
        let mut w = block(3000, 8);
        for i in 0..3000 {
            w[(i, 5)] = w[(i, 2)] + 0.05 * w[(i, 5)];
        }
        let g = gram(w.as_ref());
        let mut kept = [1.0; 8];
        kept[5] = 1e-2;
        let mut r = Mat::<f64>::zeros(8, 8);
        assert!(!cholesky_qr2(
            w.clone().as_mut(),
            r.as_mut(),
            &kept,
            g.as_ref()
        ));
        let op = Diag(vec![1.0; 3000]);
        let empty = Mat::<f64>::zeros(3000, 0);
        let mut seed = 0;
        let original = w.clone();
        orthonormalize_block(
            &op,
            empty.as_ref(),
            w.as_mut(),
            r.as_mut(),
            &kept,
            g.as_ref(),
            &mut seed,
        );
        assert!(orthogonality_error(w.as_ref()) < 1e-13);
        assert!((&w * &r - &original).norm_max() < 1e-12);
    }

    #[test]
    fn finds_largest_of_a_diagonal_with_multiplicities() {
        // Eigenvalues 1/(1 + l(l+1)) with multiplicity 2l+1, like a sphere's spectrum.
        let mut d = Vec::new();
        for l in 0..30 {
            for _ in 0..(2 * l + 1) {
                d.push(1.0 / (1.0 + (l * (l + 1)) as f64));
            }
        }
        let op = Diag(d.clone());
        for reorth in [STRICT_REORTH_RATIO, FAST_REORTH_RATIO] {
            let p = LanczosParams {
                block: 4,
                max_basis: 48,
                tolerance: 1e-10,
                max_restarts: 200,
                reorth,
            };
            // The fast reorthogonalization may give up on such exact
            // multiplicities (spectrum.rs then retries strictly), but it must
            // never return wrong pairs.
            let res = match largest_eigenpairs(&op, 16, &p, &crate::Cancel::never()) {
                Ok(r) => r,
                Err(e) if reorth == FAST_REORTH_RATIO => {
                    assert!(matches!(e, MeshError::NotConverged { .. }));
                    continue;
                }
                Err(e) => panic!("{e}"),
            };
            let mut want = d.clone();
            want.sort_by(|a, b| b.total_cmp(a));
            for (g, w) in res.values.iter().zip(&want) {
                assert!((g - w).abs() < 1e-9, "{g} vs {w}");
            }
            // Orthonormal Ritz vectors.
            let g = res.vectors.transpose() * &res.vectors;
            for i in 0..16 {
                for j in 0..16 {
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((g[(i, j)] - want).abs() < 1e-10);
                }
            }
        }
    }
}
