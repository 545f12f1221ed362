//! Spectral descriptors and the search over their signs and order.
//!
//! The descriptor of a vertex `v` is the truncated global point signature of
//! Rustamov (2007), `f(v) = (phi_1(v) / sqrt(lambda_1), ..., phi_k(v) /
//! sqrt(lambda_k))`, with `phi_i` the eigenfunctions after the constant one,
//! orthonormal in the mass inner product. Under a global scaling by `s`,
//! `phi_i` scales by `1/s` and `lambda_i` by `1/s^2`, so `f` is unchanged.
//!
//! Eigenfunctions are defined up to sign and order; the search over both is
//! [`match_kit::alignment::hypotheses`].

use mesh_core::{Eigenbasis, MatchError};

/// `n x k` descriptors (row-major) from the eigenpairs `skip..skip + k` of a
/// basis.
pub fn global_point_signature(
    basis: &Eigenbasis,
    skip: usize,
    k: usize,
) -> Result<Vec<f64>, MatchError> {
    if basis.k() < skip + k {
        return Err(MatchError::TooSmall {
            what: "eigenpairs",
            have: basis.k(),
            need: skip + k,
        });
    }
    let n = basis.vectors.nrows();
    let mut out = vec![0.0; n * k];
    for c in 0..k {
        let lambda = basis.values[skip + c];
        if !(lambda > 0.0 && lambda.is_finite()) {
            return Err(MatchError::Degenerate {
                what: format!("eigenvalue {}", skip + c),
                value: lambda,
            });
        }
        let s = 1.0 / lambda.sqrt();
        for (i, v) in basis.vector(skip + c).iter().enumerate() {
            out[i * k + c] = s * v;
        }
    }
    Ok(out)
}
