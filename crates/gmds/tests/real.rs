//! GMDS on the ten real SHREC'10 isometry pairs (dog and horse), scored with
//! the paper's measure; skipped without `../shared/data`. Prints the per-pair
//! errors recorded in docs/results.md.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::EvalSamples;
use gmds::{GmdsMatcher, GmdsParams};
use mesh_core::Matcher;
use std::sync::Arc;

#[test]
fn real_isometry_pairs_are_matched_within_twenty() {
    let Some(data) = test_kit::data_dir(env!("CARGO_MANIFEST_DIR")) else {
        return;
    };
    let m = GmdsMatcher::new(GmdsParams::default()).unwrap();
    let methods: [Arc<dyn Matcher>; 1] = [Arc::new(m)];
    let scores = benchmark::real::isometry_pairs(
        &data.join("shrec10"),
        &methods,
        EvalSamples::All,
        |_, _| false,
    )
    .unwrap();
    for s in &scores {
        let rel = s
            .diagnostics
            .iter()
            .find(|(k, _)| k == "relative_stress")
            .map_or(f64::NAN, |(_, v)| *v);
        eprintln!(
            "{} | gmds {:.2} (relative stress {rel:.3}, {:.1} s)",
            s.pair.stem(),
            s.d,
            s.seconds
        );
    }
    // The paper: 15.73 at strength 1, 31.40 over strengths <= 5; issue 10
    // asks for at most 20.
    assert_eq!(scores.len(), 10);
    let avg = scores.iter().map(|s| s.d).sum::<f64>() / 10.0;
    eprintln!("gmds average {avg:.2}");
    assert!(avg <= 20.0, "gmds: average error {avg:.2}");
}
