//! Self-matching: a creature matched to a randomly renumbered copy of itself
//! comes out exact, every vertex (or every vertex mirrored), and its
//! final map turns no face against the others.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use creatures::Creature;
use fmap_matching::{FmMatcher, FmParams};
use mesh_core::{Matcher, Shape, SurfacePoint};

#[test]
fn a_permuted_copy_is_recovered_exactly() {
    for c in [Creature::Biped, Creature::Quadruped, Creature::LongNeck] {
        let creatures::PermutedCopy { x, y, order, sym } =
            test_kit::contract::permuted_copy(c, creatures::Version::default(), 23);
        let (sx, sy) = (Shape::new("x", x.clone()), Shape::new("y", y));
        // The default, and without the start free of a sign prior.
        for params in [
            FmParams::default(),
            FmParams {
                free_start: false,
                ..FmParams::default()
            },
        ] {
            let m = FmMatcher::new(params).unwrap();
            let corr = m.correspond(&sx, &sy, &mesh_core::Cancel::never()).unwrap();
            corr.validate(sy.mesh(), &x).unwrap();
            assert_eq!(corr.pairs.len(), x.n_vertices());
            let h = mesh_core::mesh::mean_edge_length(x.positions(), &x.topology().edges);
            // Per reading (direct, mirrored): vertices exact, and the largest
            // distance of the others from their truth, in mean edge lengths.
            let mut exact = [0usize; 2];
            let mut worst = [0.0f64; 2];
            for (py, px) in &corr.pairs {
                let (SurfacePoint::Vertex(yv), SurfacePoint::Vertex(xv)) = (py, px) else {
                    panic!("fm returns vertex pairs");
                };
                let truth = order[yv.idx()];
                for (r, t) in [truth, sym[truth as usize]].into_iter().enumerate() {
                    let d = mesh_core::geometry::dist(
                        x.positions()[xv.idx()],
                        x.positions()[t as usize],
                    );
                    exact[r] += usize::from(xv.0 == t);
                    worst[r] = worst[r].max(d / h);
                }
            }
            let r = usize::from(exact[1] > exact[0]);
            let n = corr.pairs.len();
            eprintln!(
                "{}: {} of {n} exact ({}), the others within {:.2} mean edges",
                c.name(),
                exact[r],
                ["direct", "mirrored"][r],
                worst[r]
            );
            assert!(
                exact[r] == n,
                "{}: {} of {n} exact, others within {:.2} mean edges",
                c.name(),
                exact[r],
                worst[r]
            );
            // An exact map (or its mirror image) turns no face the other way.
            let mixed = corr
                .diagnostics
                .iter()
                .find(|(name, _)| name == "mixed_orientation_final")
                .map(|&(_, v)| v);
            assert_eq!(mixed, Some(0.0), "{}", c.name());
        }
    }
}
