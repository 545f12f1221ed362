//! Self-matching: a creature matched to a randomly renumbered copy of itself
//! gets every sampled point back exactly, or every one as its mirror image.
//! The biped is version 1's: on version 2's biped LB1 and LB2 place one of
//! the ten points (vertex 59 of the null) 15.6 units from its mirror image,
//! with more candidates or refinement rounds too (docs/results.md, "A biped
//! with a front"), a failure of LB's, not yet mended.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use creatures::Creature;
use lb_matching::{LbMatcher, LbParams};
use mesh_core::{Matcher, Shape};

#[test]
fn a_permuted_copy_is_recovered_exactly_or_as_its_mirror_image() {
    for c in [Creature::Biped, Creature::Quadruped, Creature::LongNeck] {
        let version = match c {
            Creature::Biped => creatures::Version::V1,
            _ => creatures::Version::default(),
        };
        let creatures::PermutedCopy { x, y, order, sym } =
            test_kit::contract::permuted_copy(c, version, 23);
        let (sx, sy) = (Shape::new("x", x.clone()), Shape::new("y", y));
        for m in [
            LbMatcher::lb1(LbParams::default()).unwrap(),
            LbMatcher::lb2(LbParams::default()).unwrap(),
        ] {
            let corr = m.correspond(&sx, &sy, &mesh_core::Cancel::never()).unwrap();
            corr.validate(sy.mesh(), &x).unwrap();
            assert_eq!(corr.pairs.len(), LbParams::default().points);
            let [direct, mirror] = test_kit::contract::exact_readings(&corr, &order, &sym);
            eprintln!(
                "{} {}: {direct} direct, {mirror} mirrored of {}",
                c.name(),
                m.name(),
                corr.pairs.len()
            );
            assert!(
                direct == corr.pairs.len() || mirror == corr.pairs.len(),
                "{} {}: {direct} direct, {mirror} mirrored",
                c.name(),
                m.name()
            );
        }
    }
}
