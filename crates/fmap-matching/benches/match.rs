//! Time per pair of fm at about 25k vertices: the procedural biped
//! (`--vertices 25000`) against its first pose renumbered at random, and,
//! when `../shared/data` is present, the real dog (25,290 vertices) against
//! its first isometry, and the real horse (19,248) against its first. The null
//! is prepared once beforehand (eigenbasis and subsample, as a sweep does); the
//! target's eigenbasis is computed inside the timed region. `*-prepare-null` times that preparation alone.
//! Each pair runs fm's defaults and the basis of 200 grown on the whole
//! meshes from 100 by 10 (`grown-200`, see `docs/results.md`).

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use fmap_matching::{FmMatcher, FmParams};
use mesh_core::{Matcher, Shape};

fn pairs() -> Vec<benchmark::timing::TimingPair> {
    let data = test_kit::data_dir(env!("CARGO_MANIFEST_DIR"));
    let shrec10 = data.map(|d| d.join("shrec10"));
    benchmark::timing::timing_pairs(shrec10.as_deref(), &[2, 3]).unwrap()
}

fn bench(c: &mut Criterion) {
    for (name, x, y) in pairs() {
        let null = Shape::new(name.clone(), x);
        let mut g = c.benchmark_group(format!("match-{name}"));
        g.sample_size(10);
        let grown = FmParams {
            k_max: 200,
            descriptor_k: 100,
            subsample_k_max: 100,
            dense_step: 10,
            ..FmParams::default()
        };
        for (label, params) in [("fm", FmParams::default()), ("grown-200", grown)] {
            let m = FmMatcher::new(params).unwrap();
            g.bench_function(format!("{label}-prepare-null"), |bch| {
                bch.iter(|| {
                    let fresh = Shape::new("null", null.mesh().clone());
                    m.prepare(&fresh).unwrap()
                })
            });
            m.prepare(&null).unwrap();
            g.bench_function(label, |bch| {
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
