//! A map with a part read the other way: the long neck of the default
//! dataset welded at strength 4 (`docs/results.md`, "Parts read the other
//! way, found by balls of rings"). fm's rounds read its hind quarter
//! mirrored under a front read directly; the balls of rings find that part
//! and the mirrored map, which commutes better with the Laplacians, is kept.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::{EvalSamples, Evaluator, FieldCache};
use creatures::{Creature, CreatureParams};
use dataset::{Class, NullShape, PairKey, Plan, generate_one};
use fmap_matching::{FmMatcher, FmParams};
use mesh_core::{Correspondence, Matcher, Shape};

fn diagnostic(corr: &Correspondence, name: &str) -> Option<f64> {
    corr.diagnostics
        .iter()
        .find(|(n, _)| n == name)
        .map(|d| d.1)
}

#[test]
fn a_part_read_the_other_way_is_sent_to_its_mirror_image() {
    let built = creatures::build(
        Creature::LongNeck,
        &CreatureParams {
            vertices: 3000,
            seed: 2010,
            ..CreatureParams::default()
        },
    )
    .unwrap();
    let null = NullShape::new("longneck", built.null.clone()).unwrap();
    let sym = dataset::layout::symmetry_of(&built.null).unwrap();
    let plan = Plan::new(&null, 3, 2010).unwrap();
    let key = PairKey {
        shape: 3,
        class: Class::Topology,
        strength: 4,
    };
    let welded = generate_one(&null, &key, &plan, None, 2010).unwrap();
    let (x, y) = (
        Shape::new("x", built.null.clone()),
        Shape::new("y", welded.mesh),
    );
    // The paper's measure, every vertex scored exactly.
    let fields = FieldCache::new(
        &built.null,
        geodesics::Method::Fmm,
        benchmark::fields::DEFAULT_BUDGET,
    )
    .unwrap();
    let evaluator = Evaluator::new(built.null.clone(), sym, fields).unwrap();
    let run = |params: FmParams| {
        let corr = FmMatcher::new(params).unwrap().correspond(&x, &y).unwrap();
        let score = evaluator
            .score_pair(y.mesh(), &welded.labels, &[&corr], EvalSamples::All)
            .unwrap()
            .pop()
            .unwrap()
            .unwrap();
        (score.d, corr)
    };
    let (mended, corr) = run(FmParams::default());
    let (left, plain) = run(FmParams {
        // The ball test runs, the mending does not (this map reflects on
        // far less than 0.45 of its area).
        mend_reflected_above: 0.45,
        ..FmParams::default()
    });
    let share = diagnostic(&plain, "reflected").unwrap();
    let after = diagnostic(&corr, "reflected_mended").unwrap();
    eprintln!("reflected {share:.3} -> {after:.3}; D {left:.2} -> {mended:.2}");
    assert!(share > 0.05, "the unmended map reflects on {share:.3} of Y");
    assert!(after < 0.5 * share, "{after:.3} after, {share:.3} before");
    assert!(mended < 0.6 * left, "D {left:.2} -> {mended:.2}");
}
