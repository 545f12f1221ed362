//! Self-matching: a creature matched to a randomly renumbered copy of itself
//! reaches a near-zero stress, and its points land at the true places or all
//! at their mirror images.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use creatures::Creature;
use geodesics::{Engine, Method, Source};
use gmds::{GmdsMatcher, GmdsParams};
use mesh_core::{Matcher, Shape, SurfacePoint};

#[test]
fn a_permuted_copy_is_matched_with_near_zero_stress() {
    for c in [Creature::Biped, Creature::Quadruped, Creature::LongNeck] {
        let creatures::PermutedCopy { x, y, order, sym } =
            test_kit::contract::permuted_copy(c, creatures::Version::default(), 29);
        let (sx, sy) = (Shape::new("x", x.clone()), Shape::new("y", y));
        let m = GmdsMatcher::new(GmdsParams::default()).unwrap();
        let s = m.solve(&sx, &sy, &mesh_core::Cancel::never()).unwrap();
        let rel = (s.history.last().unwrap().last().unwrap() / s.norm).sqrt();
        let corr = m.correspond(&sx, &sy, &mesh_core::Cancel::never()).unwrap();
        corr.validate(sy.mesh(), &x).unwrap();
        // Mean distance of the matched points to the truth, and to its mirror.
        let engine = Engine::new(Method::Fmm, &x, &x.topology()).unwrap();
        let mut row = vec![0.0; x.n_vertices()];
        let (mut direct, mut mirror) = (0.0, 0.0);
        for (py, px) in &corr.pairs {
            let SurfacePoint::Vertex(yv) = py else {
                panic!("GMDS samples vertices of Y")
            };
            engine.distances(&[Source::Point(*px)], &mut row).unwrap();
            let t = order[yv.idx()] as usize;
            direct += row[t];
            mirror += row[sym[t] as usize];
        }
        let k = corr.pairs.len() as f64;
        let err = (direct / k).min(mirror / k) / x.area().sqrt();
        eprintln!(
            "{}: relative stress {rel:.4}, error {err:.4} of sqrt(area)",
            c.name()
        );
        assert!(rel < 0.02, "{}: relative stress {rel}", c.name());
        assert!(err < 0.02, "{}: error {err} of sqrt(area)", c.name());
    }
}
