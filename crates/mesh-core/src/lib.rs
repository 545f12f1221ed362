//! # mesh-core
//!
//! What every correspondence method of the workspace shares:
//!
//! - [`TriMesh`]: `f64` positions and `u32` triangles, validated on construction
//!   (indices in range, finite coordinates, no face repeating a vertex), with
//!   typed ids [`VertexId`], [`FaceId`] and per-element geometry (areas, normals,
//!   lumped mass, mean edge length, degenerate faces).
//! - [`topology`]: edges, CSR vertex/face adjacency, boundary loops, connected
//!   components, manifoldness, Euler characteristic and genus.
//! - [`io`]: OFF in every form found in the wild (including the SHREC'10
//!   variant), OBJ, PLY ASCII and binary (ply-rs-bw) and SHREC'10 `.labels`;
//!   every parse error names the file, the line and what was expected.
//! - [`laplacian`]: cotangent stiffness with lumped mass, Gaussian-weighted
//!   graph Laplacians, unnormalized and normalized, and the combinatorial
//!   graph Laplacian, as `(L, M)` pencils;
//!   [`intrinsic`]: the intrinsic Delaunay triangulation and its Laplacian.
//! - [`spectrum`]: the smallest eigenpairs of `L x = lambda M x` by shift-invert
//!   block Lanczos ([`lanczos`]) on a sparse Cholesky factorization
//!   ([`cholesky`]), dense for small meshes, residuals checked.
//! - [`sampling`] (farthest point sampling over any [`sampling::DistanceField`]),
//!   [`knn`] (kd-tree and brute-force nearest neighbours), [`symmetry`] (mirror
//!   maps with a quality report).
//! - [`matcher`]: the [`Matcher`] trait, [`Correspondence`] and [`SurfacePoint`],
//!   and the per-shape [`Shape`] cache through which methods and pairs share work.
//! - [`qap`]: a quadratic assignment over candidates, solved by branch and
//!   bound (LB's correspondence, GMDS's initialization).
//! - [`shapes`]: analytic test shapes (grid, icosphere, torus, tetrahedron).
//!
//! Library code never prints and never panics on bad input: it returns
//! [`MeshError`] (or [`MatchError`]) values that the runner turns into messages.

pub mod alignment;
pub mod cholesky;
pub mod decimate;
pub mod error;
pub mod geometry;
pub mod ids;
pub mod intrinsic;
pub mod io;
pub mod knn;
pub mod lanczos;
pub mod laplacian;
pub mod matcher;
pub mod mesh;
pub mod qap;
pub mod sampling;
pub mod shapes;
pub mod spectrum;
pub mod surface;
pub mod symmetry;
pub mod topology;

pub use error::{MeshError, Result};
pub use ids::{FaceId, VertexId};
pub use laplacian::{LaplacianKind, Operator};
pub use matcher::{Correspondence, Density, MatchError, Matcher, Shape, ShapeCache, SurfacePoint};
pub use mesh::TriMesh;
pub use spectrum::{Eigenbasis, SpectrumParams};
pub use topology::Topology;
