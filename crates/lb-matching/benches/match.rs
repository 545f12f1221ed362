//! Time per pair of LB1 and LB2 at about 25k vertices: the procedural biped
//! (`--vertices 25000`) against its first pose renumbered at random, and,
//! when `../shared/data` is present, the real dog (25,290 vertices) against
//! its first isometry. The null is prepared once beforehand (eigenbasis and
//! pool, as a sweep does); the target's eigenbasis and fields are computed
//! inside the timed region. `*-prepare-null` times that preparation alone.

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use lb_matching::{LbMatcher, LbParams};
use mesh_core::{Matcher, Shape};

fn pairs() -> Vec<benchmark::timing::TimingPair> {
    let data = test_kit::data_dir(env!("CARGO_MANIFEST_DIR"));
    let shrec10 = data.map(|d| d.join("shrec10"));
    benchmark::timing::timing_pairs(shrec10.as_deref(), &[2]).unwrap()
}

fn bench(c: &mut Criterion) {
    for (name, x, y) in pairs() {
        let null = Shape::new(name.clone(), x);
        let mut g = c.benchmark_group(format!("match-{name}"));
        g.sample_size(10);
        for m in [
            LbMatcher::lb1(LbParams::default()).unwrap(),
            LbMatcher::lb2(LbParams::default()).unwrap(),
        ] {
            g.bench_function(format!("{}-prepare-null", m.name()), |bch| {
                bch.iter(|| {
                    let fresh = Shape::new("null", null.mesh().clone());
                    m.prepare(&fresh).unwrap()
                })
            });
            m.prepare(&null).unwrap();
            g.bench_function(m.name(), |bch| {
                bch.iter(|| {
                    let t = Shape::new("target", y.clone());
                    m.correspond(&null, &t).unwrap()
                })
            });
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
