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

pub use cholesky::Cholesky;
pub use laplacian::{LaplacianKind, Operator};
pub use sparse::SparseMatrix;
pub use spectrum::{Eigenbasis, SpectrumParams};
