//! The matcher contract: what every method's tests check the same way.

use benchmark::EvalSamples;
use benchmark::real::RealScore;
use creatures::{Creature, CreatureParams, PermutedCopy, Version};
use dataset::PairKey;
use mesh_core::{Correspondence, MatchError, Matcher, MeshError, Shape, SurfacePoint, shapes};
use std::sync::Arc;

/// The error behind any [`MatchError::InShape`] wrappers.
pub fn cause(error: &MatchError) -> &MatchError {
    match error {
        MatchError::InShape { source, .. } => cause(source),
        e => e,
    }
}

/// What a method does with a shape of several components.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Disconnected {
    /// It needs one component and says so.
    Refused,
    /// It matches each component (as the graph-spectral methods do).
    Matched,
}

/// Bad shapes give typed errors, never panics, and a small valid pair works:
///
/// - a tetrahedron, as X or as Y, is too small ([`MatchError::TooSmall`],
///   or [`MeshError::TooSmall`] from an operator or eigensolver);
/// - two disjoint spheres, where the method refuses them
///   ([`Disconnected::Refused`]), are refused by `prepare` as X for their
///   components ([`MatchError::Components`]), and as Y either so or as
///   points that are not connected ([`MatchError::NotConnected`]); where it
///   matches them ([`Disconnected::Matched`]) both work and the
///   correspondence is valid;
/// - an icosphere of `subdivisions` matched to itself gives `pairs(&sphere)`
///   pairs.
///
/// Panics (fails the test) naming the method and the case otherwise.
pub fn bad_shapes_are_errors(
    matcher: &dyn Matcher,
    disconnected: Disconnected,
    subdivisions: u32,
    pairs: impl Fn(&Shape) -> usize,
) {
    let name = matcher.name();
    let sphere = Shape::new("sphere", shapes::icosphere(subdivisions, 1.0));
    let tiny = Shape::new("tetrahedron", shapes::tetrahedron());
    let two = Shape::new("two", shapes::two_spheres(subdivisions));
    let refused = |case: &str, result: Result<Correspondence, MatchError>| match result {
        Ok(_) => panic!("{name}: {case} was matched"),
        Err(e) => e,
    };
    for (case, x, y) in [
        ("a tetrahedron as Y", &sphere, &tiny),
        ("a tetrahedron as X", &tiny, &sphere),
    ] {
        let e = refused(case, matcher.correspond(x, y, &mesh_core::Cancel::never()));
        assert!(
            matches!(
                cause(&e),
                MatchError::TooSmall { .. } | MatchError::Mesh(MeshError::TooSmall { .. })
            ),
            "{name}, {case}: {e:?}"
        );
    }
    match disconnected {
        Disconnected::Refused => {
            let e = refused(
                "two spheres as Y",
                matcher.correspond(&sphere, &two, &mesh_core::Cancel::never()),
            );
            assert!(
                matches!(
                    cause(&e),
                    MatchError::Components { .. } | MatchError::NotConnected { .. }
                ),
                "{name}, two spheres as Y: {e:?}"
            );
            let e = matcher.prepare(&two).err();
            assert!(
                matches!(e.as_ref().map(cause), Some(MatchError::Components { .. })),
                "{name}, two spheres prepared as X: {e:?}"
            );
        }
        Disconnected::Matched => {
            matcher
                .prepare(&two)
                .unwrap_or_else(|e| panic!("{name}: two spheres prepared as X: {e}"));
            let c = matcher
                .correspond(&sphere, &two, &mesh_core::Cancel::never())
                .unwrap_or_else(|e| panic!("{name}: two spheres as Y: {e}"));
            c.validate(two.mesh(), sphere.mesh())
                .unwrap_or_else(|e| panic!("{name}: two spheres as Y: {e}"));
        }
    }
    let c = matcher
        .correspond(&sphere, &sphere, &mesh_core::Cancel::never())
        .unwrap_or_else(|e| panic!("{name}: the sphere against itself: {e}"));
    assert_eq!(c.pairs.len(), pairs(&sphere), "{name}: pairs on the sphere");
}

/// `creature` at 3000 vertices (seed 5, `version`) and a copy renumbered
/// with seed `seed` (see [`creatures::permuted_copy`]).
pub fn permuted_copy(creature: Creature, version: Version, seed: u64) -> PermutedCopy {
    let params = CreatureParams {
        vertices: 3000,
        seed: 5,
        version,
    };
    creatures::permuted_copy(creature, &params, seed)
        .unwrap_or_else(|e| panic!("{creature}: permuted copy: {e}"))
}

/// How many of `corr`'s pairs `(y, x)` of vertices put `x` at the truth
/// `order[y]` (first) and at its mirror image `sym[order[y]]` (second).
/// Panics on a pair that is not two vertices.
pub fn exact_readings(corr: &Correspondence, order: &[u32], sym: &[u32]) -> [usize; 2] {
    let mut exact = [0; 2];
    for (py, px) in &corr.pairs {
        let (SurfacePoint::Vertex(yv), SurfacePoint::Vertex(xv)) = (py, px) else {
            panic!("expected vertex pairs, got {py:?} -> {px:?}");
        };
        let truth = order[yv.idx()];
        exact[0] += usize::from(xv.0 == truth);
        exact[1] += usize::from(xv.0 == sym[truth as usize]);
    }
    exact
}

/// The ten real SHREC'10 isometry pairs scored for `methods` (leaving out
/// `(method, pair)` where `skip` says so), a line per score on the terminal
/// with `detail(score)` after the error; `None` when the reference data is
/// absent (see [`crate::data_dir`]).
pub fn real_isometry_scores(
    manifest_dir: &str,
    methods: &[Arc<dyn Matcher>],
    samples: EvalSamples,
    skip: impl Fn(usize, &PairKey) -> bool + Sync,
    detail: impl Fn(&RealScore) -> String,
) -> Option<Vec<RealScore>> {
    let data = crate::data_dir(manifest_dir)?;
    let scores = benchmark::real::isometry_pairs(&data.join("shrec10"), methods, samples, skip)
        .unwrap_or_else(|e| panic!("scoring the real pairs: {e}"));
    for s in &scores {
        eprintln!(
            "{} | {} {:.10} ({:.1} s){}",
            s.pair.stem(),
            methods[s.method].name(),
            s.d,
            s.seconds,
            detail(s)
        );
    }
    Some(scores)
}

/// The mean error of method `method` over its scores (NaN if it has none,
/// so no bound holds), and how many there are.
pub fn mean_error(scores: &[RealScore], method: usize) -> (f64, usize) {
    let d: Vec<f64> = scores
        .iter()
        .filter(|s| s.method == method)
        .map(|s| s.d)
        .collect();
    (d.iter().sum::<f64>() / d.len() as f64, d.len())
}
