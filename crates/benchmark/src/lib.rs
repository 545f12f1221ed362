//! # benchmark
//!
//! The evaluation of SHREC'10 (Bronstein et al., Eurographics 3DOR 2010): the
//! error measure with the symmetric ground truth ([`measure`]), distance fields
//! shared between methods and pairs ([`fields`]), correspondence files
//! ([`mapfile`]), the records and Tables 1-6 of a sweep ([`tables`]) in
//! Markdown, CSV, JSON and LaTeX, the sweep executor that runs methods on
//! pairs and records them ([`sweep`]), methods that are programs
//! ([`external`]) or directories of maps computed elsewhere ([`precomputed`]),
//! and matchers scored on the real isometry pairs ([`real`]). The protocol is
//! in `docs/protocol.md`.
//!
//! Cost: one geodesic field on the null per evaluated ground-truth vertex
//! (fast marching by default, `O(V log V)` each), cached; a dense map is read at
//! `S` samples (512 by default), so `S` fields per pair, fewer when methods or
//! pairs share ground-truth vertices.

pub mod error;
pub mod external;
pub mod fields;
pub mod mapfile;
pub mod measure;
pub mod precomputed;
pub mod real;
pub mod sweep;
pub mod tables;
pub mod timing;

pub use error::{BenchError, Result};
pub use fields::FieldCache;
pub use measure::{EvalSamples, Evaluator, Score};
pub use tables::{Record, Status, Tables};
