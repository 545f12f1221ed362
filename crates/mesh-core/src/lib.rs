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
//! - [`spectral`]: the Laplacian pencils `(L, M)` (cotangent with lumped
//!   mass, Gaussian-weighted graph Laplacians unnormalized and normalized, the
//!   combinatorial graph Laplacian, the intrinsic Delaunay cotangent operator),
//!   the sparse Cholesky factorization, and the smallest eigenpairs of
//!   `L x = lambda M x` by shift-invert block Lanczos, dense for small meshes,
//!   residuals checked.
//! - [`remesh`]: decimation by edge collapse with tangential relaxation, and
//!   closest-point projection onto a surface.
//! - [`sampling`] (farthest point sampling over any [`sampling::DistanceField`]),
//!   [`knn`] (nearest neighbours: kiddo's kd-tree, brute force), [`symmetry`] (mirror
//!   maps with a quality report).
//! - [`matcher`]: the [`Matcher`] trait, [`Correspondence`] and [`SurfacePoint`],
//!   and the per-shape [`Shape`] cache through which methods and pairs share work.
//! - [`shapes`]: analytic test shapes (grid, icosphere, torus, tetrahedron).
//!
//! Library code never prints and never panics on bad input: it returns
//! [`MeshError`] (or [`MatchError`]) values that the runner turns into messages.

pub mod cancel;
pub mod descent;
pub mod error;
pub mod geometry;
pub mod handles;
pub mod ids;
pub mod io;
pub mod knn;
pub mod matcher;
pub mod mesh;
pub mod remesh;
pub mod sampling;
pub mod shapes;
pub mod spectral;
pub mod symmetry;
pub mod topology;

pub use cancel::{Cancel, Stopped};
pub use error::{MeshError, Result};
pub use ids::{FaceId, VertexId};
pub use matcher::{
    CacheKey, Correspondence, Density, KeyF64, MatchError, Matcher, OutputDefect, Shape,
    ShapeCache, SurfacePoint,
};
pub use mesh::TriMesh;
pub use spectral::{Eigenbasis, LaplacianKind, Operator, SpectrumParams};
pub use topology::Topology;
