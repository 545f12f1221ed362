//! LB1 and LB2 on the ten real SHREC'10 isometry pairs (dog and horse),
//! scored with the paper's measure; skipped without `../shared/data`. Prints
//! the per-pair errors recorded in docs/results.md.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::EvalSamples;
use lb_matching::{LbMatcher, LbParams};
use mesh_core::Matcher;
use std::sync::Arc;

#[test]
fn real_isometry_pairs_are_matched_within_the_papers_errors() {
    let Some(data) = test_kit::data_dir(env!("CARGO_MANIFEST_DIR")) else {
        return;
    };
    let lb1 = LbMatcher::lb1(LbParams::default()).unwrap();
    let lb2 = LbMatcher::lb2(LbParams::default()).unwrap();
    let methods: [Arc<dyn Matcher>; 2] = [Arc::new(lb1), Arc::new(lb2)];
    let scores = benchmark::real::isometry_pairs(
        &data.join("shrec10"),
        &methods,
        EvalSamples::All,
        |_, _| false,
    )
    .unwrap();
    for s in &scores {
        eprintln!(
            "{} | {} {:.2}",
            s.pair.stem(),
            methods[s.method].name(),
            s.d
        );
    }
    // The paper's averages over isometry strengths <= 5: 8.68 and 12.78.
    for (i, bound) in [9.0, 13.0].into_iter().enumerate() {
        let d: Vec<f64> = scores
            .iter()
            .filter(|s| s.method == i)
            .map(|s| s.d)
            .collect();
        assert_eq!(d.len(), 10);
        let avg = d.iter().sum::<f64>() / 10.0;
        eprintln!("{} average {avg:.2}", methods[i].name());
        assert!(
            avg <= bound,
            "{}: average error {avg:.2}",
            methods[i].name()
        );
    }
}
