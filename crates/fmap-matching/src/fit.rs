//! The functional map from descriptors: a linear least-squares problem in the
//! `k^2` entries of `C`.
//!
//! With `A, B` the descriptors of X and Y in their reduced bases (`k x e`),
//! `Lx, Ly` the diagonal eigenvalue matrices, and operator pairs `(P, Q)` (the
//! multiplication and orientation operators of a descriptor on X and on Y),
//! `C` minimizes
//!
//! `|C A - B|^2 + w_lap |C Lx - Ly C|^2 + w_comm sum |C P - Q C|^2
//!  + w_orient sum |C P' - Q' C|^2 + w_prior |C[..m, ..m] - C_h|^2`,
//!
//! the last term pulling the first `m` columns towards one hypothesis of the
//! eigenfunctions' signs and order.
//!
//! Written on `vec(C)` (column-major), every term is `|T vec(C) - t|^2`:
//! `vec(C A) = (A^T (x) I) vec(C)`, `vec(C P - Q C) = (P^T (x) I - I (x) Q)
//! vec(C)`. The normal equations (`k^2 x k^2`, 400 x 400 for `k = 20`) are
//! solved by a dense Cholesky factorization. Cost `O(k^6)` per operator pair.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use mesh_core::MatchError;

/// `P^T (x) I - I (x) Q` for `k x k` operators.
fn commutator(p: &Mat<f64>, q: &Mat<f64>) -> Mat<f64> {
    let k = p.nrows();
    let kk = k * k;
    // Row index of vec(C P - Q C) entry (i, j) is j k + i; column of C_ab is b k + a.
    Mat::from_fn(kk, kk, |r, col| {
        let (i, j) = (r % k, r / k);
        let (a, b) = (col % k, col / k);
        // (C P)_ij = sum_b C_ib P_bj: coefficient of C_ab is [a == i] P_bj.
        let cp = if a == i { p[(b, j)] } else { 0.0 };
        // (Q C)_ij = sum_a Q_ia C_aj: coefficient of C_ab is [b == j] Q_ia.
        let qc = if b == j { q[(i, a)] } else { 0.0 };
        cp - qc
    })
}

/// The terms of the fit.
pub struct Terms<'a> {
    /// Descriptors of X in its basis (`k x e`).
    pub a: &'a Mat<f64>,
    /// Descriptors of Y in its basis (`k x e`).
    pub b: &'a Mat<f64>,
    /// Eigenvalues of X and Y (the first `k`).
    pub lx: &'a [f64],
    /// See `lx`.
    pub ly: &'a [f64],
    /// Weight of the Laplacian commutativity.
    pub w_lap: f64,
    /// Operator pairs `(P on X, Q on Y, weight)`.
    pub operators: &'a [(Mat<f64>, Mat<f64>, f64)],
    /// A prior `(C_h, m, w)`: `w |C[..m, ..m] - C_h|^2` (an alignment of the
    /// first eigenfunctions by sign and order).
    pub prior: Option<(Mat<f64>, usize, f64)>,
}

/// Solve for `C` (`k x k`).
pub fn fit(t: &Terms<'_>) -> Result<Mat<f64>, MatchError> {
    let k = t.a.nrows();
    let kk = k * k;
    // Data term: Gram (A A^T) (x) I, right-hand side vec(B A^T).
    let aat = t.a * t.a.transpose();
    let bat = t.b * t.a.transpose();
    let mut n = Mat::from_fn(kk, kk, |r, c| {
        let (i, j) = (r % k, r / k);
        let (a, b) = (c % k, c / k);
        if i == a { aat[(j, b)] } else { 0.0 }
    });
    let mut rhs = Mat::from_fn(kk, 1, |r, _| bat[(r % k, r / k)]);
    // Laplacian term, diagonal: (lx_j - ly_i)^2 for C_ij, scaled to the
    // largest eigenvalue so that the weight reads alike at every k.
    let top = t.lx[k - 1].max(t.ly[k - 1]).max(1e-300);
    for r in 0..kk {
        let (i, j) = (r % k, r / k);
        let d = (t.lx[j] - t.ly[i]) / top;
        n[(r, r)] += t.w_lap * d * d;
    }
    if let Some((ch, m, w)) = &t.prior {
        for j in 0..*m {
            for i in 0..*m {
                let r = j * k + i;
                n[(r, r)] += w;
                rhs[(r, 0)] += w * ch[(i, j)];
            }
        }
    }
    for (p, q, w) in t.operators {
        let c = commutator(p, q);
        n += (c.transpose() * &c) * faer::Scale(*w);
    }
    // A tiny ridge keeps the system definite when the descriptors are few.
    let trace: f64 = (0..kk).map(|r| n[(r, r)]).sum::<f64>() / kk as f64;
    for r in 0..kk {
        n[(r, r)] += 1e-9 * trace.max(1e-300);
    }
    let llt = n.llt(Side::Lower).map_err(|e| MatchError::SolverFailed {
        what: "the functional map's normal equations",
        detail: format!("{e:?}"),
    })?;
    llt.solve_in_place(&mut rhs);
    let c = Mat::from_fn(k, k, |i, j| rhs[(j * k + i, 0)]);
    if (0..k).any(|i| (0..k).any(|j| !c[(i, j)].is_finite())) {
        return Err(MatchError::NonFinite {
            what: "the functional map",
        });
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_commutator_is_the_vectorized_c_p_minus_q_c() {
        let k = 3;
        let p = Mat::from_fn(k, k, |i, j| (i * 3 + j) as f64 * 0.1 + 1.0);
        let q = Mat::from_fn(k, k, |i, j| ((i + 2 * j) % 4) as f64 - 1.5);
        let c = Mat::from_fn(k, k, |i, j| (i as f64 - j as f64) * 0.7 + 0.2);
        let direct = &c * &p - &q * &c;
        let t = commutator(&p, &q);
        let v = Mat::from_fn(k * k, 1, |r, _| c[(r % k, r / k)]);
        let tv = &t * &v;
        for r in 0..k * k {
            assert!((tv[(r, 0)] - direct[(r % k, r / k)]).abs() < 1e-12);
        }
    }

    #[test]
    fn a_map_that_fits_exactly_is_recovered() {
        // B = C0 A with C0 diagonal +-1 and matching operators: the fit gives C0.
        let (k, e) = (4, 6);
        let a = Mat::from_fn(k, e, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 2.0 + 0.1 * i as f64
        });
        let c0 = Mat::from_fn(k, k, |i, j| {
            if i == j {
                if i % 2 == 0 { 1.0 } else { -1.0 }
            } else {
                0.0
            }
        });
        let b = &c0 * &a;
        let lx = [0.0, 1.0, 2.0, 3.0];
        let p = Mat::from_fn(k, k, |i, j| if i == j { i as f64 } else { 0.3 });
        let q = &c0 * &p * c0.transpose();
        let c = fit(&Terms {
            a: &a,
            b: &b,
            lx: &lx,
            ly: &lx,
            w_lap: 1.0,
            operators: &[(p, q, 1.0)],
            prior: None,
        })
        .unwrap();
        for i in 0..k {
            for j in 0..k {
                assert!((c[(i, j)] - c0[(i, j)]).abs() < 1e-6, "{i} {j}");
            }
        }
    }
}
