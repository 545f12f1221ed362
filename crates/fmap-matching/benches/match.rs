//! Time per pair of fm at about 25k vertices: the procedural biped
//! (`--vertices 25000`; version 2's and, the 32k-vertex biped, version 1's)
//! against its first pose renumbered at random, and,
//! when `../shared/data` is present, the real dog (25,290 vertices) against
//! its first isometry, and the real horse (19,248) against its first. The null
//! is prepared once beforehand (eigenbasis and subsample, as a sweep does); the
//! target's eigenbasis is computed inside the timed region. `*-prepare-null` times that preparation alone.
//! Each pair runs fm's defaults (on these meshes a basis of 200, grown on
//! the whole meshes from 120 by 20) and, beside them in the same run, fm
//! with a basis of 100 at every size (`k100`, the defaults before the basis
//! grew with the mesh; `docs/results.md`), and fm without the reflected
//! parts' test and mending (`unmended`), fm with the start chosen at
//! `select_size` alone (`one-path`, fm before its three paths), and fm
//! with its subsample ZoomOut growing by 4 (`step4`, fm before it grew by
//! 2), and fm whose free start is fitted without the orientation operators
//! (`free-unoriented`, fm before issue 54).
//!
//! `match-zoo12-*`: the validation zoo's largest member (`runner generate
//! --zoo`'s shape 12) at 20,000 vertices requested (28,546 made) against its
//! first pose renumbered, fm and fm without its twisted parts placed again
//! (`twisted`): issue 55's aim is at most 10 s for `*-prepare-null` and
//! the match together.
//!
//! `search-2000x100/*`: one ZoomOut map step's nearest-neighbour search
//! on 2,000 points of 100 coordinates, in `f64` (`nearest_rows`) and in
//! `f32` checked in `f64` (`nearest_rows_checked`, what ZoomOut runs).

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use fmap_matching::{FmMatcher, FmParams};

fn bench(c: &mut Criterion) {
    let k100 = FmParams {
        k_max: 100,
        ..FmParams::default()
    };
    let unmended = FmParams {
        mend_reflected_above: 0.5,
        ..FmParams::default()
    };
    let one_path = FmParams {
        select_paths: 1,
        ..FmParams::default()
    };
    let step4 = FmParams {
        step: 4,
        ..FmParams::default()
    };
    let free_unoriented = FmParams {
        free_orient: 0.0,
        ..FmParams::default()
    };
    let fm = FmMatcher::new(FmParams::default()).unwrap();
    let free_unoriented = FmMatcher::new(free_unoriented).unwrap();
    let step4 = FmMatcher::new(step4).unwrap();
    let one_path = FmMatcher::new(one_path).unwrap();
    let k100 = FmMatcher::new(k100).unwrap();
    let unmended = FmMatcher::new(unmended).unwrap();
    let matchers = [
        ("fm", &fm as &dyn mesh_core::Matcher),
        ("k100", &k100 as &dyn mesh_core::Matcher),
        ("unmended", &unmended as &dyn mesh_core::Matcher),
        ("one-path", &one_path as &dyn mesh_core::Matcher),
        ("step4", &step4 as &dyn mesh_core::Matcher),
        (
            "free-unoriented",
            &free_unoriented as &dyn mesh_core::Matcher,
        ),
    ];
    test_kit::bench::time_matchers(c, env!("CARGO_MANIFEST_DIR"), &[2, 3], &matchers);
    // The biped of version 1 at 25,000 vertices requested (31,970 made):
    // the 32k-vertex biped issue 22's time aim names.
    let v1 = benchmark::timing::biped_pair(creatures::Version::V1, 25000).unwrap();
    test_kit::bench::time_pairs(c, vec![v1], &matchers);
    let twisted = FmMatcher::new(FmParams {
        untwist: false,
        ..FmParams::default()
    })
    .unwrap();
    let zoo = benchmark::timing::zoo_pair(12, 20000).unwrap();
    test_kit::bench::time_pairs(
        c,
        vec![zoo],
        &[
            ("fm", &fm as &dyn mesh_core::Matcher),
            ("twisted", &twisted as &dyn mesh_core::Matcher),
        ],
    );
}

fn search(c: &mut Criterion) {
    use fmap_matching::zoomout::{nearest_rows, nearest_rows_checked};
    let (n, k) = (2000, 100);
    let embedding = |seed: f64| {
        faer::Mat::from_fn(n, k, |i, j| {
            ((i as f64 + seed) * (j as f64 + 1.0) * 0.013).sin() / (j as f64 + 1.0).sqrt()
        })
    };
    let (q, db) = (embedding(0.3), embedding(0.0));
    let mut group = c.benchmark_group("search-2000x100");
    group.bench_function("f64", |b| b.iter(|| nearest_rows(q.as_ref(), db.as_ref())));
    group.bench_function("checked", |b| {
        b.iter(|| nearest_rows_checked(q.as_ref(), db.as_ref()))
    });
    group.finish();
}

criterion_group!(benches, bench, search);
criterion_main!(benches);
