//! fm on the ten real SHREC'10 isometry pairs (dog and horse), scored with
//! the paper's measure; skipped without `../shared/data`. Prints the per-pair
//! errors recorded in docs/results.md.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::EvalSamples;
use fmap_matching::{FmMatcher, FmParams};
use mesh_core::Matcher;
use std::sync::Arc;

#[test]
fn real_isometry_pairs_beat_the_pyfm_reference() {
    let Some(data) = test_kit::data_dir(env!("CARGO_MANIFEST_DIR")) else {
        return;
    };
    let fm = FmMatcher::new(FmParams::default()).unwrap();
    let methods: [Arc<dyn Matcher>; 1] = [Arc::new(fm)];
    let scores = benchmark::real::isometry_pairs(
        &data.join("shrec10"),
        &methods,
        EvalSamples::All,
        |_, _| false,
    )
    .unwrap();
    for s in &scores {
        eprintln!("{} | fm {:.10} ({:.1} s)", s.pair.stem(), s.d, s.seconds);
    }
    assert_eq!(scores.len(), 10);
    let avg = scores.iter().map(|s| s.d).sum::<f64>() / 10.0;
    eprintln!("fm average {avg:.2}");
    // The pyFM reference of issue 11 on four of these pairs: 2.23 and 1.92
    // (dog, strengths 1 and 5), 35.4 and 29.7 (horse), averaging 17.3; no
    // pair may mix orientations as its horse maps do.
    assert!(avg < 5.0, "average {avg:.2}");
    for s in &scores {
        assert!(s.d < 8.0, "{}: {:.2}", s.pair.stem(), s.d);
    }
}
