//! The sampling class: a new triangulation of the null's surface with a given
//! fraction of its vertices, none of them at a null vertex's position.
//!
//! 1. Decimate by edge collapse, shortest edge first, lengths jittered by up
//!    to 10% with the seed so that each seed gives its own triangulation, and
//!    relax tangentially on the null surface ([`mesh_core::remesh::decimate`]).
//! 2. Ground truth: each new vertex's nearest null vertex.

use crate::edit::{Derived, check_manifold};
use crate::error::{DatasetError, Result};
use crate::null::NullShape;
use crate::params::{self, at};
use mesh_core::remesh::decimate::decimate;
use rand::Rng;

/// Rounds of tangential relaxation.
const RELAX_ROUNDS: usize = 4;

/// Resample at strength `k`: `SAMPLING_FRACTIONS[k]` of the null's vertices.
pub fn resample(null: &NullShape, k: u8, rng: &mut impl Rng) -> Result<Derived> {
    let n = null.n_vertices();
    let target = ((params::SAMPLING_FRACTIONS[at(k)] * n as f64).round() as usize).max(12);
    let d = decimate(&null.mesh, &null.topo, target, RELAX_ROUNDS, &mut || {
        rng.random()
    })?;
    let topo = d.mesh.topology();
    check_manifold(&topo).map_err(|reason| DatasetError::Transform {
        what: format!("sampling.{k}"),
        reason: format!("the new triangulation is not a manifold: {reason}"),
    })?;
    Ok(Derived {
        mesh: d.mesh,
        origin: d.origin,
    })
}
