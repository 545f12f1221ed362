//! SM1 and SM2 on the ten real SHREC'10 isometry pairs (dog and horse, which
//! share their null's triangulation), scored with the paper's measure; skipped
//! without `../shared/data`. Prints the per-pair errors recorded in
//! docs/results.md.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::EvalSamples;
use mesh_core::Matcher;
use spectral_matching::{EdgeDistance, SmParams, SpectralMatcher};
use std::sync::Arc;
use test_kit::contract::real_isometry_scores;

#[test]
fn real_isometry_pairs_are_matched() {
    // The defaults (hop distances), and edge lengths for comparison (reported,
    // not held to the bound; slow to register, so on strength 1 only).
    let length = SmParams {
        distance: EdgeDistance::Length,
        ..SmParams::default()
    };
    let matchers = [
        SpectralMatcher::sm1(SmParams::default()).unwrap(),
        SpectralMatcher::sm2(SmParams::default()).unwrap(),
        SpectralMatcher::sm1(length).unwrap(),
        SpectralMatcher::sm2(length).unwrap(),
    ];
    let methods: Vec<Arc<dyn Matcher>> = matchers
        .into_iter()
        .map(|m| Arc::new(m) as Arc<dyn Matcher>)
        .collect();
    let lengths =
        |s: &benchmark::real::RealScore| if s.method < 2 { "" } else { " (lengths)" }.to_string();
    let Some(scores) = real_isometry_scores(
        env!("CARGO_MANIFEST_DIR"),
        &methods,
        EvalSamples::default(),
        |i, pair| i >= 2 && pair.strength > 1,
        lengths,
    ) else {
        return;
    };
    for (i, m) in methods.iter().enumerate() {
        let d: Vec<f64> = scores
            .iter()
            .filter(|s| s.method == i)
            .map(|s| s.d)
            .collect();
        let avg = d.iter().sum::<f64>() / d.len() as f64;
        let tag = if i < 2 { "" } else { " (lengths)" };
        eprintln!("{}{tag} average {avg:.3} over {} pairs", m.name(), d.len());
        if i < 2 {
            assert_eq!(d.len(), 10);
            // The paper's 0.00: every pair within half a hundredth.
            assert!(d.iter().all(|&v| v < 0.005), "{}: errors {d:?}", m.name());
        }
    }
}
