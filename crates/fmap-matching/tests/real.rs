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
    // pair may mix orientations as its horse maps do. fm averages 1.93
    // (docs/results.md), at most 3.10 (horse 1); the bounds leave room for
    // the last bits of the eigenbases, which differ between machines.
    assert!(avg < 2.3, "average {avg:.2}");
    for s in &scores {
        assert!(s.d < 3.5, "{}: {:.2}", s.pair.stem(), s.d);
        let pyfm = match s.pair.stem().as_str() {
            "0002.isometry.1" => 2.23,
            "0002.isometry.5" => 1.92,
            _ => continue,
        };
        assert!(
            s.d < pyfm,
            "{}: {:.2} against pyFM's {pyfm}",
            s.pair.stem(),
            s.d
        );
    }
}
