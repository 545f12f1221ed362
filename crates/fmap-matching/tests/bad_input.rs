//! The matcher contract's bad shapes (typed errors, never panics), and
//! parameters refused by name.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use fmap_matching::{FmMatcher, FmParams};
use mesh_core::MatchError;
use test_kit::contract::Disconnected;

#[test]
fn bad_shapes_are_errors() {
    let m = FmMatcher::new(FmParams::default()).unwrap();
    // The matched shape is dense: every vertex of Y gets a point.
    test_kit::contract::bad_shapes_are_errors(&m, Disconnected::Refused, 3, |y| {
        y.mesh().n_vertices()
    });
    // Bad parameters name the field.
    let p = FmParams {
        k_init: 1,
        ..FmParams::default()
    };
    let e = FmMatcher::new(p).unwrap_err();
    assert!(
        matches!(e, MatchError::InvalidParameter { name: "k_init", .. }),
        "{e:?}"
    );
    for ratio in [0.0, -1.0, f64::NAN] {
        let p = FmParams {
            spike_ratio: ratio,
            ..FmParams::default()
        };
        let e = FmMatcher::new(p).unwrap_err();
        assert!(
            matches!(
                e,
                MatchError::InvalidParameter {
                    name: "spike_ratio",
                    ..
                }
            ),
            "{ratio}: {e:?}"
        );
    }
    let off = FmParams {
        spike_ratio: f64::INFINITY,
        ..FmParams::default()
    };
    assert!(FmMatcher::new(off).is_ok());
}
