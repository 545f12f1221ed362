//! mesh-core
pub mod cholesky;
pub mod error;
pub mod geometry;
pub mod ids;
pub mod io;
pub mod knn;
pub mod lanczos;
pub mod laplacian;
pub mod mesh;
pub mod shapes;
pub mod spectrum;
pub mod topology;
