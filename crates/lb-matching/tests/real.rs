//! LB1 and LB2 on the ten real SHREC'10 isometry pairs (dog and horse),
//! scored with the paper's measure; skipped without `../shared/data`. Prints
//! the per-pair errors recorded in docs/results.md.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::EvalSamples;
use lb_matching::{LbMatcher, LbParams};
use mesh_core::Matcher;
use std::sync::Arc;
use test_kit::contract::{mean_error, real_isometry_scores};

#[test]
fn real_isometry_pairs_are_matched_within_the_papers_errors() {
    let lb1 = LbMatcher::lb1(LbParams::default()).unwrap();
    let lb2 = LbMatcher::lb2(LbParams::default()).unwrap();
    let methods: [Arc<dyn Matcher>; 2] = [Arc::new(lb1), Arc::new(lb2)];
    let Some(scores) = real_isometry_scores(
        env!("CARGO_MANIFEST_DIR"),
        &methods,
        EvalSamples::All,
        |_, _| false,
        |_| String::new(),
    ) else {
        return;
    };
    // The paper's averages over isometry strengths <= 5: 8.68 and 12.78.
    for (i, bound) in [9.0, 13.0].into_iter().enumerate() {
        let (avg, n) = mean_error(&scores, i);
        let name = methods[i].name();
        eprintln!("{name} average {avg:.2}");
        assert_eq!(n, 10);
        assert!(avg <= bound, "{name}: average error {avg:.2}");
    }
}
