//! # match-kit
//!
//! Building blocks of correspondence that several methods share but not all,
//! so they live beside the methods rather than in `mesh-core`:
//!
//! - [`qap`]: a quadratic assignment of candidate labels, solved exactly by
//!   depth-first branch and bound within a node budget (LB's correspondence,
//!   GMDS's initialization);
//! - [`alignment`]: the order and signs of two shapes' eigenfunctions, by a
//!   beam search scored with the Chamfer distance between descriptor clouds
//!   (LB's descriptors, the functional map's initial hypotheses).
//!
//! The crate depends on `mesh-core` only (for its kd-tree); the methods
//! depend on it, never the other way.

pub mod alignment;
pub mod qap;
