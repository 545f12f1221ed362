//! Self-matching: a shape matched to a randomly renumbered copy of itself is
//! recovered vertex for vertex (or as its mirror image), deterministically.
//!
//! The shapes are creatures retriangulated by the dataset's sampling class:
//! an irregular triangulation, as real scans have. (On a creature's own
//! subdivision mesh the hop-weighted graph has local automorphisms, a limb's
//! ring turned by a quarter, which no spectral method can tell apart.)

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use creatures::{Creature, CreatureParams};
use mesh_core::{MatchError, Matcher, Shape};
use spectral_matching::{NearestSearch, SmParams, SpectralMatcher};
use test_kit::contract::Disconnected;

#[test]
fn a_permuted_copy_is_recovered_exactly_or_as_its_mirror_image() {
    for c in [Creature::Biped, Creature::Quadruped] {
        let b = creatures::build(c, &CreatureParams::default()).unwrap();
        let null = dataset::NullShape::new(c.name(), b.null).unwrap();
        let key = dataset::PairKey {
            shape: 1,
            class: dataset::Class::Sampling,
            strength: 1,
        };
        let plan = dataset::Plan::new(&null, 1, 5).unwrap();
        let x = dataset::generate_one(&null, &key, &plan, None, 5)
            .unwrap()
            .mesh;
        let order = mesh_core::shapes::permutation(x.n_vertices(), 17);
        let y = x.permuted(&order).unwrap();
        // The retriangulated shape is only nearly symmetric: its mirror map
        // (nearest vertex to each reflected vertex) is the symmetric answer.
        let sym = mesh_core::symmetry::mirror_map(&x, Some(mesh_core::symmetry::Axis::X), 0.0)
            .unwrap()
            .map;
        let (sx, sy) = (Shape::new("x", x.clone()), Shape::new("y", y));
        // SM as it was before the screening.
        let unscreened = SmParams {
            screening: false,
            finalists: 4,
            candidates: 16,
            new_order_finalist: false,
            ..SmParams::default()
        };
        // SM as it was before 48 dimensions: 16, every search by kd-tree.
        let sixteen = SmParams {
            refine_k: 16,
            compare_k: None,
            search: NearestSearch::KdTree,
            candidates: 16,
            prescreened: 16,
            new_order_finalist: false,
            ..SmParams::default()
        };
        // Every trial screened on all points, the best two the finalists.
        let unprescreened = SmParams {
            prescreened: spectral_matching::CANDIDATES,
            new_order_finalist: false,
            ..SmParams::default()
        };
        for m in [
            SpectralMatcher::sm1(SmParams::default()).unwrap(),
            SpectralMatcher::sm2(SmParams::default()).unwrap(),
            SpectralMatcher::sm1(unscreened).unwrap(),
            SpectralMatcher::sm1(sixteen).unwrap(),
            SpectralMatcher::sm2(unprescreened).unwrap(),
        ] {
            let corr = m.correspond(&sx, &sy, &mesh_core::Cancel::never()).unwrap();
            let map = corr.vertex_map(&x).unwrap();
            let direct = map.iter().zip(&order).filter(|(a, b)| a == b).count();
            let mirror = map
                .iter()
                .zip(&order)
                .filter(|(a, b)| **a == sym[**b as usize])
                .count();
            let n = map.len();
            assert!(
                direct == n || mirror == n,
                "{c} {}: {direct} direct and {mirror} mirrored of {n}",
                m.name()
            );
            // Deterministic.
            let again = m.correspond(&sx, &sy, &mesh_core::Cancel::never()).unwrap();
            assert_eq!(again.pairs, corr.pairs, "{c} {}", m.name());
        }
    }
}

/// The field that validation names when it refuses `params`.
fn refused(params: SmParams) -> &'static str {
    match SpectralMatcher::sm1(params) {
        Err(MatchError::InvalidParameter { name, .. }) => name,
        Err(e) => panic!("refused for another reason: {e:?}"),
        Ok(_) => panic!("accepted"),
    }
}

#[test]
fn bad_parameters_are_named() {
    let defaults = SmParams::default;
    assert_eq!(refused(SmParams { k: 0, ..defaults() }), "k");
    assert!(matches!(
        SpectralMatcher::sm2(SmParams {
            outliers: 1.0,
            ..defaults()
        }),
        Err(MatchError::InvalidParameter {
            name: "outliers",
            ..
        })
    ));
    // The screening stops between `k` and `refine_k`.
    for screening_k in [4, 49] {
        assert_eq!(
            refused(SmParams {
                screening_k,
                ..defaults()
            }),
            "screening_k"
        );
    }
    assert!(
        SpectralMatcher::sm1(SmParams {
            screening_k: 8,
            ..defaults()
        })
        .is_ok()
    );
    assert_eq!(
        refused(SmParams {
            screening_points: 5,
            ..defaults()
        }),
        "screening_points"
    );
    // The finalists are compared between `k` and `refine_k` dimensions.
    for compare_k in [4, 49] {
        assert_eq!(
            refused(SmParams {
                compare_k: Some(compare_k),
                ..defaults()
            }),
            "compare_k"
        );
    }
    assert_eq!(
        refused(SmParams {
            search: NearestSearch::Descent(0),
            ..defaults()
        }),
        "search.descent"
    );
    assert_eq!(
        refused(SmParams {
            refine_breadth: 0,
            ..defaults()
        }),
        "refine_breadth"
    );
    for candidates in [0, 257] {
        assert_eq!(
            refused(SmParams {
                candidates,
                ..defaults()
            }),
            "candidates"
        );
    }
    for finalists in [0, spectral_matching::CANDIDATES + 1] {
        assert_eq!(
            refused(SmParams {
                finalists,
                ..defaults()
            }),
            "finalists"
        );
    }
    // The prescreening passes on at least the finalists.
    for prescreened in [0, 1, 257] {
        assert_eq!(
            refused(SmParams {
                prescreened,
                ..defaults()
            }),
            "prescreened"
        );
    }
    for prescreen_points in [15, spectral_matching::SAMPLE_POINTS + 1] {
        assert_eq!(
            refused(SmParams {
                prescreen_points,
                ..defaults()
            }),
            "prescreen_points"
        );
    }
}

#[test]
fn bad_shapes_are_errors() {
    for m in [
        SpectralMatcher::sm1(SmParams::default()).unwrap(),
        SpectralMatcher::sm2(SmParams::default()).unwrap(),
    ] {
        test_kit::contract::bad_shapes_are_errors(&m, Disconnected::Matched, 2, |y| {
            y.mesh().n_vertices()
        });
    }
}
