//! The long neck of the default dataset welded at strength 4
//! (`docs/results.md`, "Parts read the other way, found by balls of rings"
//! and "Three paths, chosen by their final maps' distortion").
//!
//! Grown from the start chosen at `select_size` alone, fm's rounds read
//! its hind quarter mirrored under a front read directly; the balls of
//! rings find that part and the mirrored map, which commutes better with
//! the Laplacians, is kept. With the default three paths, the path grown
//! from size 30 ends in a map with no such part, and its distortion
//! chooses it.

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

/// fm on the welded long neck with `params`: D (every vertex scored
/// exactly) and the correspondence.
struct WeldedLongNeck {
    x: Shape,
    y: Shape,
    labels: Vec<u32>,
    evaluator: Evaluator,
}

impl WeldedLongNeck {
    fn new() -> Self {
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
        let fields = FieldCache::new(
            &built.null,
            geodesics::Method::Fmm,
            benchmark::fields::DEFAULT_BUDGET,
        )
        .unwrap();
        Self {
            x: Shape::new("x", built.null.clone()),
            y: Shape::new("y", welded.mesh),
            labels: welded.labels,
            evaluator: Evaluator::new(built.null, sym, fields).unwrap(),
        }
    }

    fn run(&self, params: FmParams) -> (f64, Correspondence) {
        let corr = FmMatcher::new(params)
            .unwrap()
            .correspond(&self.x, &self.y)
            .unwrap();
        let score = self
            .evaluator
            .score_pair(self.y.mesh(), &self.labels, &[&corr], EvalSamples::All)
            .unwrap()
            .pop()
            .unwrap()
            .unwrap();
        (score.d, corr)
    }
}

/// One path: the start chosen at `select_size` alone.
fn one_path() -> FmParams {
    FmParams {
        select_paths: 1,
        ..FmParams::default()
    }
}

#[test]
fn a_part_read_the_other_way_is_sent_to_its_mirror_image() {
    let pair = WeldedLongNeck::new();
    let (mended, corr) = pair.run(one_path());
    let (left, plain) = pair.run(FmParams {
        // The ball test runs, the mending does not (this map reflects on
        // far less than 0.45 of its area).
        mend_reflected_above: 0.45,
        ..one_path()
    });
    let share = diagnostic(&plain, "reflected").unwrap();
    let after = diagnostic(&corr, "reflected_mended").unwrap();
    eprintln!("reflected {share:.3} -> {after:.3}; D {left:.2} -> {mended:.2}");
    assert!(share > 0.05, "the unmended map reflects on {share:.3} of Y");
    assert!(after < 0.5 * share, "{after:.3} after, {share:.3} before");
    assert!(mended < 0.6 * left, "D {left:.2} -> {mended:.2}");
}

#[test]
fn the_least_distorted_of_three_paths_is_chosen() {
    let pair = WeldedLongNeck::new();
    let (alone, _) = pair.run(one_path());
    let (chosen, corr) = pair.run(FmParams::default());
    let path = diagnostic(&corr, "selection_path").unwrap();
    let distortion = |i: usize| diagnostic(&corr, &format!("distortion_{i}")).unwrap();
    eprintln!(
        "D {alone:.2} alone, {chosen:.2} chosen (path {path}); distortions {:.4} {:.4} {:.4}",
        distortion(0),
        distortion(1),
        distortion(2)
    );
    assert_eq!(diagnostic(&corr, "paths"), Some(3.0));
    assert!(path > 0.0, "the first path was kept");
    let least = (0..3).map(distortion).fold(f64::INFINITY, f64::min);
    assert_eq!(distortion(path as usize), least);
    assert!(least < 0.96 * distortion(0), "within the margin");
    assert!(alone > 10.0 && chosen < 1.0, "D {alone:.2} -> {chosen:.2}");
}
