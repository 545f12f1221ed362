//! fm on the ten real SHREC'10 isometry pairs (dog and horse), scored with
//! the paper's measure; skipped without `../shared/data`. Prints the per-pair
//! errors recorded in docs/results.md.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::EvalSamples;
use fmap_matching::{FmMatcher, FmParams};
use mesh_core::Matcher;
use std::sync::Arc;
use test_kit::contract::{mean_error, real_isometry_scores};

#[test]
fn real_isometry_pairs_beat_the_pyfm_reference() {
    let fm = FmMatcher::new(FmParams::default()).unwrap();
    let methods: [Arc<dyn Matcher>; 1] = [Arc::new(fm)];
    let Some(scores) = real_isometry_scores(
        env!("CARGO_MANIFEST_DIR"),
        &methods,
        EvalSamples::All,
        |_, _| false,
        |_| String::new(),
    ) else {
        return;
    };
    let (avg, n) = mean_error(&scores, 0);
    assert_eq!(n, 10);
    eprintln!("fm average {avg:.2}");
    // The pyFM reference of issue 11 on four of these pairs: 2.23 and 1.92
    // (dog, strengths 1 and 5), 35.4 and 29.7 (horse), averaging 17.3; no
    // pair may mix orientations as its horse maps do.
    assert!(avg < 5.0, "average {avg:.2}");
    for s in &scores {
        assert!(s.d < 8.0, "{}: {:.2}", s.pair.stem(), s.d);
    }
}
