//! # geodesics
//!
//! Geodesic distances on triangle meshes, three engines behind one interface:
//!
//! | engine | what | accuracy | cost per source |
//! |---|---|---|---|
//! | [`Dijkstra`] | shortest paths along edges | upper bound, off by the zig-zag of edge paths | `O(E log V)` |
//! | [`FastMarching`] | Kimmel & Sethian 1998, with unfolding of obtuse triangles | first order in the edge length | `O(V log V)` |
//! | [`HeatMethod`] | Crane, Weischedel & Wardetzky 2013, on the intrinsic Delaunay triangulation | smoothed by the time step `t = h^2` | two sparse solves |
//!
//! [`Engine`] wraps any of them; it computes fields from one or several sources
//! ([`Source`]: vertices or points on faces), streams rows for many sources in
//! parallel without holding an `N x N` matrix ([`Engine::rows`]), and implements
//! [`mesh_core::sampling::DistanceField`], so geodesic farthest point sampling is
//! [`mesh_core::sampling::farthest_point_sampling`] on an engine. [`interpolate`]
//! reads a field at a surface point, and [`sample_distances`] gives the matrix of
//! distances among samples that LB and GMDS need. Measured errors against the
//! exact geodesics of the reference data are in `docs/performance.md`.

mod dijkstra;
mod engine;
mod field;
mod fmm;
mod heap;
mod heat;
mod pending;
mod source;
mod work;

pub use dijkstra::Dijkstra;
pub use engine::{Engine, Method, shape_engine};
pub use field::{interpolate, sample_distances};
pub use fmm::FastMarching;
pub use heat::{HeatMethod, HeatParams};
pub use source::Source;
pub use work::FieldWork;

pub(crate) use pending::Pending;
