//! Gaussian noise: fm smooths both bases when Y is much rougher than X
//! ([`fmap_matching::denoise`]), and a noisy copy of a creature (the
//! dataset's noise class at its strongest) comes back close to its truth.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use creatures::{Creature, CreatureParams};
use fmap_matching::{FmMatcher, FmParams};
use mesh_core::{Matcher, Shape, SurfacePoint};
use rand::SeedableRng;

/// The mean distance of each vertex's image from its truth (or from its
/// truth's mirror image, whichever reading is closer), in mean edges.
fn mean_error(x: &mesh_core::TriMesh, sym: &[u32], corr: &mesh_core::Correspondence) -> f64 {
    let h = x.mean_edge_length();
    let mut sums = [0.0; 2];
    for (py, px) in &corr.pairs {
        let (SurfacePoint::Vertex(yv), SurfacePoint::Vertex(xv)) = (py, px) else {
            panic!("fm returns vertex pairs");
        };
        for (r, t) in [yv.0, sym[yv.idx()]].into_iter().enumerate() {
            sums[r] +=
                mesh_core::geometry::dist(x.positions()[xv.idx()], x.positions()[t as usize]);
        }
    }
    sums[0].min(sums[1]) / corr.pairs.len() as f64 / h
}

#[test]
fn a_noisy_copy_is_smoothed_and_comes_back_near_its_truth() {
    let built = creatures::build(
        Creature::Quadruped,
        &CreatureParams {
            vertices: 3000,
            seed: 2010,
            ..CreatureParams::default()
        },
    )
    .unwrap();
    let null = dataset::NullShape::new("quadruped", built.null.clone()).unwrap();
    let sym = dataset::layout::symmetry_of(&built.null).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    // Strength 5 keeps the null's numbering: the truth is the identity.
    let noisy = dataset::deform::noise(&null, 5, &mut rng).unwrap();
    let (sx, sy) = (
        Shape::new("x", built.null.clone()),
        Shape::new("y", noisy.mesh),
    );
    let fm = FmMatcher::new(FmParams::default()).unwrap();
    let fmap_matching::Denoised {
        smoothed,
        roughness_ratio: ratio,
    } = fm.denoised(&sx, &sy).unwrap();
    assert!(
        smoothed.is_some(),
        "not smoothed (roughness ratio {ratio:.2})"
    );
    let corr = fm
        .correspond(&sx, &sy, &mesh_core::Cancel::never())
        .unwrap();
    corr.validate(sy.mesh(), sx.mesh()).unwrap();
    let diagnostic = |name: &str| corr.diagnostics.iter().find(|(n, _)| n == name).unwrap().1;
    assert_eq!(diagnostic("denoised_y"), 1.0);
    let with = mean_error(&built.null, &sym, &corr);
    // The same pair without the smoothing, for the record.
    let plain = FmMatcher::new(FmParams {
        denoise_ratio: f64::INFINITY,
        ..FmParams::default()
    })
    .unwrap()
    .correspond(
        &sx,
        &Shape::new("y", sy.mesh().clone()),
        &mesh_core::Cancel::never(),
    )
    .unwrap();
    let without = mean_error(&built.null, &sym, &plain);
    eprintln!(
        "quadruped, noise 5: roughness ratio {ratio:.2}; mean error {with:.2} mean edges smoothed, {without:.2} without"
    );
    assert!(with < 1.0, "mean error {with:.2} mean edges");
}

#[test]
fn a_clean_pair_is_not_smoothed() {
    let creatures::PermutedCopy { x, y, .. } =
        test_kit::contract::permuted_copy(Creature::Biped, creatures::Version::default(), 3);
    let fm = FmMatcher::new(FmParams::default()).unwrap();
    let fmap_matching::Denoised {
        smoothed,
        roughness_ratio: ratio,
    } = fm
        .denoised(&Shape::new("x", x), &Shape::new("y", y))
        .unwrap();
    assert!(smoothed.is_none());
    assert!(
        (ratio - 1.0).abs() < 1e-9,
        "a permuted copy's ratio: {ratio}"
    );
}
