//! New triangulations of a mesh's surface: decimation by edge collapse with
//! tangential relaxation, and the closest-point projection that keeps a new
//! triangulation on the original surface and carries points between two
//! triangulations of it.
//!
//! The room imports the mesh, its topology and geometry, the nearest-neighbour
//! index and [`crate::SurfacePoint`].

pub mod decimate;
pub mod surface;
