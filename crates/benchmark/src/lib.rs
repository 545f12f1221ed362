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
//! (fast marching by default, `O(V log V)` for a whole field). A dense map is
//! read at every vertex ([`exact`]): one field per ground-truth vertex, each
//! stopped where it has reached the points it reads, so a good map's fields
//! are small and a bad map's are bounded by a work budget. Sparse maps and
//! `S`-sample estimates read fields through the cache, shared between methods
//! and pairs.

pub mod error;
pub mod exact;
pub mod external;
pub mod fields;
pub mod mapfile;
pub mod measure;
pub mod names;
pub mod precomputed;
pub mod real;
pub mod sweep;
pub mod tables;
pub mod timing;

pub use error::{BenchError, Result};
pub use fields::FieldCache;
pub use measure::{EvalSamples, Evaluation, Evaluator, PointErrors, Score};
pub use tables::{Record, Status, Tables};

/// The one of `all` whose `name` is `s`; otherwise an error naming `what`
/// and listing the names (the command-line parsers of the crate's enums).
pub(crate) fn by_name<T: Copy>(
    s: &str,
    all: &[T],
    name: fn(T) -> &'static str,
    what: &str,
) -> std::result::Result<T, String> {
    all.iter().copied().find(|&v| name(v) == s).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|&v| name(v)).collect();
        format!("unknown {what} `{s}` (expected {})", names.join(", "))
    })
}
