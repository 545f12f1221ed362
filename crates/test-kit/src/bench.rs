//! The harness of the method benches: each matcher prepares a null once
//! (`<label>-prepare-null` times that alone, on a fresh shape), then matches
//! one target per iteration, the target's per-shape work inside the timed
//! region, as in a sweep.

use criterion::Criterion;
use mesh_core::{Matcher, Shape};

/// Time `matchers` (label, matcher) on the benchmark's timing pairs: the
/// procedural biped at about 25k vertices against its renumbered first
/// pose, and, when the reference data is present, the real shapes
/// `real_shapes` against their first isometry (none: the data is not looked
/// for). Ten samples a benchmark.
pub fn time_matchers(
    c: &mut Criterion,
    manifest_dir: &str,
    real_shapes: &[u16],
    matchers: &[(&str, &dyn Matcher)],
) {
    let shrec10 = if real_shapes.is_empty() {
        None
    } else {
        crate::data_dir(manifest_dir).map(|d| d.join("shrec10"))
    };
    let pairs = benchmark::timing::timing_pairs(shrec10.as_deref(), real_shapes)
        .unwrap_or_else(|e| panic!("timing pairs: {e}"));
    time_pairs(c, pairs, matchers);
}

/// Time `matchers` on `pairs` as [`time_matchers`] does.
pub fn time_pairs(
    c: &mut Criterion,
    pairs: Vec<benchmark::timing::TimingPair>,
    matchers: &[(&str, &dyn Matcher)],
) {
    for (name, x, y) in pairs {
        let null = Shape::new(name.clone(), x);
        let mut g = c.benchmark_group(format!("match-{name}"));
        g.sample_size(10);
        for &(label, m) in matchers {
            g.bench_function(format!("{label}-prepare-null"), |b| {
                b.iter(|| {
                    let fresh = Shape::new("null", null.mesh().clone());
                    m.prepare(&fresh)
                        .unwrap_or_else(|e| panic!("{label}: prepare: {e}"))
                })
            });
            m.prepare(&null)
                .unwrap_or_else(|e| panic!("{label}: prepare: {e}"));
            g.bench_function(label, |b| {
                b.iter(|| {
                    let t = Shape::new("target", y.clone());
                    m.correspond(&null, &t, &mesh_core::Cancel::never())
                        .unwrap_or_else(|e| panic!("{label}: {e}"))
                })
            });
        }
        g.finish();
    }
}
