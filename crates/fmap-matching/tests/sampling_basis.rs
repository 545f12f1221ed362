//! The resampled creatures of the default dataset whose `K = 100` cotangent
//! eigenbasis once failed its backward-error check (1.1e-8 and 2.6e-8 against
//! the tolerance 1e-8, the Lanczos iteration having converged in its own
//! measure): fm must get its basis, and match, on every one of them.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use creatures::{Creature, CreatureParams};
use dataset::{Class, NullShape, PairKey, Plan, generate_one};
use fmap_matching::{FmMatcher, FmParams};
use mesh_core::{LaplacianKind, Matcher, Shape};

#[test]
fn the_resampled_creatures_get_their_basis() {
    // The default dataset: 3,000 vertices, seed 2010, the creatures as
    // shapes 1, 2, 3.
    let seed = 2010;
    for (shape, creature, strength) in
        [(2u16, Creature::Quadruped, 1u8), (3, Creature::LongNeck, 2)]
    {
        let built = creatures::build(
            creature,
            &CreatureParams {
                vertices: 3000,
                seed,
                ..CreatureParams::default()
            },
        )
        .unwrap();
        let null = NullShape::new(creature.name(), built.null).unwrap();
        let plan = Plan::new(&null, shape, seed).unwrap();
        let key = PairKey {
            shape,
            class: Class::Sampling,
            strength,
        };
        let t = generate_one(&null, &key, &plan, None, seed).unwrap();
        let target = Shape::new(key.stem(), t.mesh);
        let basis = target.eigenbasis(LaplacianKind::Cotan, 100).unwrap();
        eprintln!(
            "{key}: backward error {:.1e}, orthogonality {:.1e}",
            basis.max_residual, basis.orthogonality_error
        );
        assert!(basis.max_residual <= 1e-8 && basis.orthogonality_error <= 1e-8);
        let x = Shape::new("null", null.mesh.clone());
        let fm = FmMatcher::new(FmParams::default()).unwrap();
        let c = fm
            .correspond(&x, &target, &mesh_core::Cancel::never())
            .unwrap();
        c.validate(target.mesh(), x.mesh()).unwrap();
    }
}
