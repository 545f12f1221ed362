//! Time per pair of SM1 and SM2 at about 25k vertices: the procedural biped
//! (`--vertices 25000`) against its first pose renumbered at random, the
//! null's eigenvectors computed once beforehand (as a sweep does) and the
//! target's inside the timed region. `*-prepare-null` times that preparation
//! alone.

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use spectral_matching::{SmParams, SpectralMatcher};

fn bench(c: &mut Criterion) {
    let sm1 = SpectralMatcher::sm1(SmParams::default()).unwrap();
    let sm2 = SpectralMatcher::sm2(SmParams::default()).unwrap();
    let matchers = [
        ("sm1", &sm1 as &dyn mesh_core::Matcher),
        ("sm2", &sm2 as &dyn mesh_core::Matcher),
    ];
    test_kit::bench::time_matchers(c, env!("CARGO_MANIFEST_DIR"), &[], &matchers);
}

criterion_group!(benches, bench);
criterion_main!(benches);
