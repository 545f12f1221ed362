//! Time per pair of GMDS at about 25k vertices: the procedural biped
//! (`--vertices 25000`) against its first pose renumbered at random, and,
//! when `../shared/data` is present, the real dog (25,290 vertices) against
//! its first isometry. The null is prepared once beforehand (the decimated X
//! and its distance matrix, as a sweep does); the target's samples and fields
//! are computed inside the timed region. `*-prepare-null` times that preparation alone.

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use gmds::{GmdsMatcher, GmdsParams};

fn bench(c: &mut Criterion) {
    let m = GmdsMatcher::new(GmdsParams::default()).unwrap();
    let matchers = [("gmds", &m as &dyn mesh_core::Matcher)];
    test_kit::bench::time_matchers(c, env!("CARGO_MANIFEST_DIR"), &[2], &matchers);
}

criterion_group!(benches, bench);
criterion_main!(benches);
