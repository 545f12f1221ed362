//! The contract between the correspondence methods and the runner: the
//! [`Matcher`] trait, the correspondence types and the per-shape cache.
//!
//! # Sharing per-shape work
//!
//! A sweep matches each null shape `X` against its 45 transformed shapes `Y`, and
//! runs several methods on each pair. Work that depends on one shape only
//! (topology, Laplacians, eigenbases, factorizations, distance rows) is therefore
//! kept in the [`Shape`] itself: a `Shape` owns its mesh and a [`ShapeCache`],
//! a thread-safe map from typed keys to `Arc`s of their values. A method asks
//! for what it needs with [`Shape::cached`]; the first request computes it
//! (concurrent requests for an equal key wait for that one computation), later
//! requests from any pair or any method get the same `Arc`.
//! The runner keeps one `Shape` per null for the whole sweep and one per
//! transformed shape while its pairs run, and calls [`Matcher::prepare`] on each
//! null before its pairs, so that the expensive part is done once and up front.
//! A key is a type implementing [`CacheKey`], one per kind of value, whose
//! fields are the parameters the value depends on; the value is computed from
//! the key alone, so a key cannot leave out a parameter the computation reads,
//! and two methods that need the same thing share it. The eigenbasis helper [`Shape::eigenbasis`] keeps the largest basis computed so far
//! for each Laplacian and serves every smaller request from it.

mod cache;
mod correspondence;
mod error;
mod shape;

pub use cache::{CacheKey, KeyF64, ShapeCache};
pub use correspondence::{Correspondence, Density, OutputDefect, PointProblem, SurfacePoint};
pub use error::MatchError;
pub use shape::Shape;

use crate::Cancel;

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
    /// `cancel` says when the run must stop: the method checks it in its
    /// long loops and returns [`MatchError::Stopped`] then.
    fn correspond(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &Cancel,
    ) -> Result<Correspondence, MatchError>;
}
