//! Time per pair of SM1 and SM2 at about 25k vertices: the procedural biped
//! (`--vertices 25000`) against its first pose renumbered at random, the
//! null's eigenvectors computed once beforehand (as a sweep does) and the
//! target's inside the timed region.

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use mesh_core::{Matcher, Shape};
use spectral_matching::{SmParams, SpectralMatcher};

fn bench(c: &mut Criterion) {
    let (name, x, target) = benchmark::timing::timing_pairs(None, &[])
        .unwrap()
        .remove(0);
    let null = Shape::new(name.clone(), x);
    let mut g = c.benchmark_group(format!("match-{name}"));
    g.sample_size(10);
    for m in [
        SpectralMatcher::sm1(SmParams::default()).unwrap(),
        SpectralMatcher::sm2(SmParams::default()).unwrap(),
    ] {
        m.prepare(&null).unwrap();
        g.bench_function(m.name(), |bch| {
            bch.iter(|| {
                let t = Shape::new("pose", target.clone());
                m.correspond(&null, &t).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
