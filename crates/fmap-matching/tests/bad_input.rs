//! Tiny and disconnected shapes give errors, never panics.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use fmap_matching::{FmMatcher, FmParams};
use mesh_core::{Matcher, Shape, shapes};

#[test]
fn bad_shapes_are_errors() {
    let m = FmMatcher::new(FmParams::default()).unwrap();
    let sphere = Shape::new("sphere", shapes::icosphere(3, 1.0));
    // Tiny: fewer vertices than the eigenfunctions needed.
    let tiny = Shape::new("tetrahedron", shapes::tetrahedron());
    let e = m.correspond(&sphere, &tiny).unwrap_err().to_string();
    assert!(e.contains("too few"), "{e}");
    let e = m.correspond(&tiny, &sphere).unwrap_err().to_string();
    assert!(e.contains("too few"), "{e}");
    // Disconnected: named as such.
    let two = Shape::new("two", shapes::two_spheres(3));
    let e = m.prepare(&two).unwrap_err().to_string();
    assert!(e.contains("components"), "{e}");
    // Bad parameters name the field.
    let p = FmParams {
        k_init: 1,
        ..FmParams::default()
    };
    let e = FmMatcher::new(p).unwrap_err().to_string();
    assert!(e.contains("k_init"), "{e}");
    for ratio in [0.0, -1.0, f64::NAN] {
        let p = FmParams {
            spike_ratio: ratio,
            ..FmParams::default()
        };
        let e = FmMatcher::new(p).unwrap_err().to_string();
        assert!(e.contains("spike_ratio"), "{ratio}: {e}");
    }
    let off = FmParams {
        spike_ratio: f64::INFINITY,
        ..FmParams::default()
    };
    assert!(FmMatcher::new(off).is_ok());
    // A small but valid pair works and is dense.
    let c = m.correspond(&sphere, &sphere).unwrap();
    assert_eq!(c.pairs.len(), sphere.mesh().n_vertices());
}
