//! Two of fm's repairs, each on a case that does not hang on the last
//! bits of the arithmetic (`docs/results.md`, "Parts read the other way,
//! found by balls of rings" and "Three paths, chosen by their final maps'
//! distortion"):
//!
//! - a map of the long neck to its first pose with the fifth of its
//!   vertices lowest along its longest axis read the other way (sent to
//!   the null's mirror images): the balls of rings find that part, and the
//!   mending sends most of it back;
//! - the biped welded at strength 5, where the path of `select_size` alone
//!   ends in a map that exchanges parts of the body and the least
//!   distorted of the three paths does not.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::{EvalSamples, Evaluator, FieldCache};
use creatures::{Creature, CreatureParams};
use dataset::{Class, NullShape, PairKey, Plan, generate_one};
use fmap_matching::reflections::{Mending, rings_for};
use fmap_matching::rounds::Rounds;
use fmap_matching::{FmMatcher, FmParams, unmix};
use mesh_core::geometry::dist;
use mesh_core::{Correspondence, Matcher, Shape};

fn diagnostic(diagnostics: &[(impl AsRef<str>, f64)], name: &str) -> Option<f64> {
    diagnostics
        .iter()
        .find(|(n, _)| n.as_ref() == name)
        .map(|d| d.1)
}

fn built(creature: Creature) -> creatures::Built {
    creatures::build(
        creature,
        &CreatureParams {
            vertices: 3000,
            seed: 2010,
            ..CreatureParams::default()
        },
    )
    .unwrap()
}

#[test]
fn a_part_read_the_other_way_is_sent_to_its_mirror_image() {
    let long_neck = built(Creature::LongNeck);
    let (x_mesh, y_mesh) = (&long_neck.null, &long_neck.poses[0]);
    let (x, y) = (
        Shape::new("x", x_mesh.clone()),
        Shape::new("y", y_mesh.clone()),
    );
    let fm = FmMatcher::new(FmParams::default()).unwrap();
    let (px, py) = (fm.prepared(&x).unwrap(), fm.prepared(&y).unwrap());
    let mirror = unmix::mirror(&x).unwrap();
    let mirror = mirror
        .as_ref()
        .as_ref()
        .expect("the long neck is symmetric");
    // The pose shares the null's vertex order: the true map is the
    // identity. The fifth of the vertices lowest along the body's longest
    // axis is sent to its mirror images.
    let positions = x_mesh.positions();
    let n = positions.len();
    let extent = |a: usize| {
        let values = positions.iter().map(|p| p[a]);
        values.clone().fold(f64::NEG_INFINITY, f64::max) - values.fold(f64::INFINITY, f64::min)
    };
    let axis = (0..3)
        .max_by(|&a, &b| extent(a).total_cmp(&extent(b)))
        .unwrap();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| positions[a][axis].total_cmp(&positions[b][axis]));
    let mut reflected: Vec<u32> = (0..n as u32).collect();
    for &v in &order[..n / 5] {
        reflected[v] = mirror[v];
    }
    let mean_edge = x_mesh.mean_edge_length();
    // The share of vertices sent more than two mean edges from the truth.
    let astray = |t: &[u32]| {
        let far =
            (0..n).filter(|&v| dist(positions[t[v] as usize], positions[v]) > 2.0 * mean_edge);
        far.count() as f64 / n as f64
    };
    let normals = x_mesh.vertex_normals();
    let p = FmParams::default();
    let mending = Mending {
        x: x_mesh,
        normals_x: &normals,
        mirror,
        lambda_x: &px.spectral.values,
        lambda_y: &py.spectral.values,
        rings: rings_for(n, p.reflection_scale),
        above: p.mend_reflected_above,
        dense_rounds: p.dense_rounds,
    };
    let rounds = Rounds::new(&px, &py);
    let mut diagnostics = Vec::new();
    let mended = mending
        .mend(
            y_mesh,
            &y.topology().unwrap(),
            &rounds,
            &reflected,
            &mut diagnostics,
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let share = diagnostic(&diagnostics, "reflected").unwrap();
    let after = diagnostic(&diagnostics, "reflected_mended");
    let (before, mended) = (astray(&reflected), mended.map(|(t, _)| astray(&t)));
    // What the dense rounds make of the true map itself.
    let settled = astray(
        &rounds
            .settle((0..n as u32).collect(), p.dense_rounds)
            .unwrap_or_else(|e| panic!("{e}"))
            .0,
    );
    eprintln!(
        "reflected {share:.3} -> {after:?}; astray {before:.3} -> {mended:?} ({settled:.3} from the truth)"
    );
    assert!(share > 0.1, "the ball test finds {share:.3} of Y reflected");
    assert!(before > 0.1, "{before:.3} of the vertices astray before");
    let mended = mended.expect("the mending is kept");
    assert!(
        after.unwrap() < 0.25 * share,
        "{after:?} of Y reflected after"
    );
    // Not all of it: the balls at the part's edge see both readings.
    assert!(
        mended < 0.6 * before,
        "{mended:.3} of the vertices astray after"
    );
    assert!(settled < 0.01, "{settled:.3} astray from the truth");
}

#[test]
fn the_least_distorted_of_three_paths_is_chosen() {
    let biped = built(Creature::Biped);
    let null = NullShape::new("biped", biped.null.clone()).unwrap();
    let sym = dataset::layout::symmetry_of(&biped.null).unwrap();
    let plan = Plan::new(&null, 1, 2010).unwrap();
    let key = PairKey {
        shape: 1,
        class: Class::Topology,
        strength: 5,
    };
    let welded = generate_one(&null, &key, &plan, None, 2010).unwrap();
    let fields = FieldCache::new(
        &biped.null,
        geodesics::Method::Fmm,
        benchmark::fields::DEFAULT_BUDGET,
    )
    .unwrap();
    let evaluator = Evaluator::new(biped.null.clone(), sym, fields).unwrap();
    let (x, y) = (
        Shape::new("x", biped.null.clone()),
        Shape::new("y", welded.mesh),
    );
    let run = |params: FmParams| -> (f64, Correspondence) {
        let corr = FmMatcher::new(params)
            .unwrap()
            .correspond(&x, &y, &mesh_core::Cancel::never())
            .unwrap();
        let score = evaluator
            .score_pair(y.mesh(), &welded.labels, &[&corr], EvalSamples::All)
            .unwrap()
            .pop()
            .unwrap()
            .unwrap();
        (score.d, corr)
    };
    // The welds left in (`cut_handles` off): with them cut, every path
    // finds the map, and there is nothing to choose.
    let (alone, _) = run(FmParams {
        select_paths: 1,
        cut_handles: false,
        ..FmParams::default()
    });
    let (chosen, corr) = run(FmParams {
        cut_handles: false,
        ..FmParams::default()
    });
    let d = &corr.diagnostics;
    let path = diagnostic(d, "selection_path").unwrap();
    let distortion = |i: usize| diagnostic(d, &format!("distortion_{i}")).unwrap();
    let paths = diagnostic(d, "paths").unwrap();
    let distortions: Vec<f64> = (0..paths as usize).map(distortion).collect();
    eprintln!(
        "D {alone:.2} alone, {chosen:.2} chosen (path {path}); distortions {distortions:.4?}"
    );
    assert!(path > 0.0, "the first path was kept");
    let least = distortions.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(distortion(path as usize), least);
    assert!(least < 0.96 * distortion(0), "within the margin");
    assert!(alone > 30.0 && chosen < 12.0, "D {alone:.2} -> {chosen:.2}");
}
