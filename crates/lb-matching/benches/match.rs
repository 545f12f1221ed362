//! Time per pair of LB1 and LB2 at about 25k vertices: the procedural biped
//! (`--vertices 25000`) against its first pose renumbered at random, and,
//! when `../shared/data` is present, the real dog (25,290 vertices) against
//! its first isometry. The null is prepared once beforehand (eigenbasis and
//! pool, as a sweep does); the target's eigenbasis and fields are computed
//! inside the timed region. `*-prepare-null` times that preparation alone.

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use lb_matching::{LbMatcher, LbParams};

fn bench(c: &mut Criterion) {
    let lb1 = LbMatcher::lb1(LbParams::default()).unwrap();
    let lb2 = LbMatcher::lb2(LbParams::default()).unwrap();
    let matchers = [
        ("lb1", &lb1 as &dyn mesh_core::Matcher),
        ("lb2", &lb2 as &dyn mesh_core::Matcher),
    ];
    test_kit::bench::time_matchers(c, env!("CARGO_MANIFEST_DIR"), &[2], &matchers);
}

criterion_group!(benches, bench);
criterion_main!(benches);
