//! The contract between the correspondence methods and the runner: the
//! [`Matcher`] trait, the correspondence types and the per-shape cache.
//!
//! # Sharing per-shape work
//!
//! A sweep matches each null shape `X` against its 45 transformed shapes `Y`, and
//! runs several methods on each pair. Work that depends on one shape only
//! (topology, Laplacians, eigenbases, factorizations, distance rows) is therefore
//! kept in the [`Shape`] itself: a `Shape` owns its mesh and a [`ShapeCache`],
//! a typed, thread-safe map from a key to an `Arc` of any value. A method asks
//! the cache for what it needs with [`ShapeCache::get_or_try_insert`]; the first
//! request computes it (concurrent requests for the same key wait for that one
//! computation), later requests from any pair or any method get the same `Arc`.
//! The runner keeps one `Shape` per null for the whole sweep and one per
//! transformed shape while its pairs run, and calls [`Matcher::prepare`] on each
//! null before its pairs, so that the expensive part is done once and up front.
//! Keys name the computation and its parameters (for example
//! `"eigenbasis/cotan"`), so two methods that need the same thing share it: the
//! eigenbasis helper [`Shape::eigenbasis`] keeps the largest basis computed so far
//! for each Laplacian and serves every smaller request from it.

mod correspondence;
mod error;
mod shape;

pub use correspondence::{Correspondence, Density, SurfacePoint};
pub use error::MatchError;
pub use shape::{Shape, ShapeCache};

/// A correspondence method. Implementations are parameterized structs (validated
/// on construction); see `docs/architecture.md` for adding one.
pub trait Matcher: Send + Sync {
    /// Short identifier used on the command line and in result files (`sm1`, `lb2`...).
    fn name(&self) -> &str;

    /// Dense or sparse output.
    fn density(&self) -> Density;

    /// Per-shape precomputation, stored in `shape.cache()`. The runner calls this
    /// once for each null shape before its pairs; the default does nothing (the
    /// method then computes what it needs lazily, still once, through the cache).
    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        let _ = shape;
        Ok(())
    }

    /// Match the transformed shape `target` (Y) to the null shape `null` (X).
    fn correspond(&self, null: &Shape, target: &Shape) -> Result<Correspondence, MatchError>;
}
