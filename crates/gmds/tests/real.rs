//! GMDS on the ten real SHREC'10 isometry pairs (dog and horse), scored with
//! the paper's measure; skipped without `../shared/data`. Prints the per-pair
//! errors recorded in docs/results.md.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::EvalSamples;
use gmds::{GmdsMatcher, GmdsParams};
use mesh_core::Matcher;
use std::sync::Arc;
use test_kit::contract::{mean_error, real_isometry_scores};

#[test]
fn real_isometry_pairs_are_matched_within_twenty() {
    let m = GmdsMatcher::new(GmdsParams::default()).unwrap();
    let methods: [Arc<dyn Matcher>; 1] = [Arc::new(m)];
    let stress = |s: &benchmark::real::RealScore| {
        let rel = s.diagnostics.iter().find(|(k, _)| k == "relative_stress");
        format!(", relative stress {:.3}", rel.map_or(f64::NAN, |(_, v)| *v))
    };
    let Some(scores) = real_isometry_scores(
        env!("CARGO_MANIFEST_DIR"),
        &methods,
        EvalSamples::All,
        |_, _| false,
        stress,
    ) else {
        return;
    };
    // The paper: 15.73 at strength 1, 31.40 over strengths <= 5; issue 10
    // asks for at most 20.
    let (avg, n) = mean_error(&scores, 0);
    eprintln!("gmds average {avg:.2}");
    assert_eq!(n, 10);
    assert!(avg <= 20.0, "gmds: average error {avg:.2}");
}
