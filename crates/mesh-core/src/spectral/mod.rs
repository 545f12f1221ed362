//! Operators and their spectra: the Laplacian pencils `(L, M)` of a mesh, the
//! intrinsic Delaunay triangulation behind the accurate cotangent operator,
//! the sparse Cholesky factorization that solves with them, and the smallest
//! eigenpairs by shift-invert block Lanczos.
//!
//! The room imports only the mesh, its topology and geometry; nothing here
//! knows about matching.

pub mod cholesky;
mod cholesky_qr;
pub mod intrinsic;
pub mod lanczos;
pub mod laplacian;
pub mod sparse;
pub mod spectrum;
pub mod tall_skinny;

/// Whether this program was built by `scripts/build-portable.sh`: faer's
/// and pulp's AVX-512 paths removed, so it runs x86-64-v3 kernels at most.
pub const PORTABLE_BUILD: bool = option_env!("SHREC10_PORTABLE").is_some();

/// The SIMD instruction set the linear algebra runs on here (faer's
/// kernels and [`tall_skinny`]'s, both chosen at run time): results in
/// the last bits depend on it, so records name it.
pub fn simd_kernels() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") && !PORTABLE_BUILD {
            "x86-64-v4"
        } else if std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
        {
            "x86-64-v3"
        } else {
            "x86-64"
        }
    }
    #[cfg(target_arch = "aarch64")]
    {
        "aarch64"
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    {
        "scalar"
    }
}

pub use cholesky::Cholesky;
pub use laplacian::{LaplacianKind, Operator};
pub use sparse::SparseMatrix;
pub use spectrum::{Eigenbasis, SpectrumParams};
