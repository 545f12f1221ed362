//! # dataset
//!
//! The SHREC'10 robust correspondence dataset (Bronstein et al., 3DOR 2010):
//! its file layout, read and written, and a generator that rebuilds its nine
//! transformation classes from any null shape.
//!
//! - [`layout`]: [`Dataset::open`] lists the pairs of a directory in the
//!   SHREC'10 layout (`NNNN.null.0.off`, `NNNN.null.0.sym`,
//!   `NNNN.<class>.<k>.off` and `.labels`), checks every label file against its
//!   mesh and reports unusable files one by one; meshes load on demand.
//! - [`mod@generate`]: the 45 transformed shapes of a null ([`NullShape`]), each
//!   from its own seed, with vertices and faces shuffled and ground-truth labels
//!   pointing from each transformed vertex to its null vertex. The rule and
//!   parameters of every class are in [`params`] and `docs/protocol.md`.
//! - [`jitter`]: a copy of a dataset with every vertex moved by a tiny
//!   seeded amount, the methods' stability check (`runner jitter`,
//!   `scripts/stability.sh`).
//!
//! Classes and their modules: isometry, scale, localscale, noise and shotnoise
//! in [`deform`] (the null's triangulation, moved); holes and micro holes in
//! [`holes`]; topology in [`weld`]; sampling in [`resample`].

pub mod class;
pub mod deform;
pub mod edit;
pub mod error;
pub mod generate;
pub mod holes;
pub mod jitter;
pub mod layout;
pub mod null;
pub mod params;
pub mod resample;
pub mod weld;

pub use class::{Class, PairKey, STRENGTHS};
pub use error::{DatasetError, Result};
pub use generate::{Plan, Transformed, generate, generate_one, write_shape};
pub use layout::{Dataset, LoadedPair, PairEntry, Problem};
pub use null::NullShape;
