//! Every creature and every member of the validation zoo at two
//! resolutions: a closed genus-0 manifold of one component, exactly
//! mirror-symmetric, well-shaped, TOSCA-sized; its poses share its vertices
//! and triangulation and are nearly isometric.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use creatures::zoo::{self, Plan, Stance, ZOO_SIZE};
use creatures::{Built, Creature, CreatureParams, build};
use mesh_core::geometry;
use mesh_core::symmetry::{Axis, mirror_map};

fn params(vertices: usize) -> CreatureParams {
    CreatureParams {
        vertices,
        seed: 2010,
        ..CreatureParams::default()
    }
}

/// The three creatures at `vertices` and the zoo's members at
/// `zoo_vertices`, each with its target count. (A zoo member's cage can be
/// finer than a creature's, so that one subdivision step already gives up
/// to 7,138 vertices: the zoo is made at 5,000 by default.)
fn everything(vertices: usize, zoo_vertices: usize) -> Vec<(Built, usize)> {
    let (p, z) = (params(vertices), params(zoo_vertices));
    Creature::ALL
        .iter()
        .map(|&c| (build(c, &p).unwrap(), vertices))
        .chain((0..ZOO_SIZE).map(|i| (zoo::build(i, &z).unwrap(), zoo_vertices)))
        .collect()
}

#[test]
fn every_creature_is_a_symmetric_well_shaped_sphere() {
    for (creatures, zoo) in [(3000, 5000), (12000, 20000)] {
        for (b, vertices) in everything(creatures, zoo) {
            let m = &b.null;
            let what = format!("{} at {vertices}", b.name);
            let n = m.n_vertices() as f64;
            assert!(
                n > 0.5 * vertices as f64 && n < 2.0 * vertices as f64,
                "{what}: {n} vertices"
            );
            let t = m.topology();
            assert!(
                t.manifold().is_oriented_manifold(),
                "{what}: {}",
                t.manifold().describe()
            );
            assert_eq!(t.n_boundary_edges(), 0, "{what}");
            assert_eq!(t.n_components(), 1, "{what}");
            assert_eq!(t.genus(), Some(0), "{what}");
            // Exact symmetry: reflected positions land on vertices, and the map
            // is a bijective involution.
            let mm = mirror_map(m, Some(Axis::X), 0.99).unwrap();
            assert!(mm.report.bijective, "{what}");
            assert_eq!(mm.report.involution_fraction, 1.0, "{what}");
            assert!(
                mm.report.plane.abs() < 1e-9,
                "{what}: plane at {}",
                mm.report.plane
            );
            for (v, &w) in mm.map.iter().enumerate() {
                let p = m.positions()[v];
                let q = m.positions()[w as usize];
                let d = geometry::dist([-p[0], p[1], p[2]], q);
                assert!(d < 1e-9, "{what}: vertex {v} reflects {d} away from {w}");
            }
            // Quality: at least 99% of triangles with a minimum angle above 20
            // degrees, none below 5.
            let a = m.min_angles();
            let good = a.iter().filter(|&&x| x > 20.0).count() as f64 / a.len() as f64;
            let worst = a.iter().copied().fold(180.0, f64::min);
            assert!(good >= 0.99, "{what}: {good} above 20 degrees");
            assert!(worst > 5.0, "{what}: smallest angle {worst}");
            // TOSCA's scale.
            let s = m.area().sqrt();
            assert!((130.0..=260.0).contains(&s), "{what}: sqrt(area) {s}");
        }
    }
}

#[test]
fn poses_share_the_triangulation_and_are_nearly_isometric() {
    for (b, _) in everything(3000, 5000) {
        let c = &b.name;
        let t = b.null.topology();
        assert_eq!(b.poses.len(), 5);
        let mut distinct = Vec::new();
        for (p, name) in b.poses.iter().zip(&b.pose_names) {
            assert_eq!(p.faces(), b.null.faces(), "{c} {name}");
            let mut sum = 0.0;
            for e in &t.edges {
                let (u, v) = (e[0] as usize, e[1] as usize);
                let l0 = geometry::dist(b.null.positions()[u], b.null.positions()[v]);
                let l1 = geometry::dist(p.positions()[u], p.positions()[v]);
                sum += (l1 - l0).abs() / l0;
            }
            let mean = sum / t.edges.len() as f64;
            assert!(mean < 0.03, "{c} {name}: mean edge change {mean}");
            // The pose moves the shape: some vertex by a tenth of its size.
            let moved = p
                .positions()
                .iter()
                .zip(b.null.positions())
                .map(|(a, b)| geometry::dist(*a, *b))
                .fold(0.0, f64::max);
            let size = b.null.area().sqrt();
            assert!(moved > 0.1 * size, "{c} {name}: largest move {moved}");
            distinct.push(p.positions()[0]);
        }
        for i in 0..5 {
            for j in i + 1..5 {
                assert_ne!(
                    b.poses[i].positions(),
                    b.poses[j].positions(),
                    "{c}: poses {i} and {j}"
                );
            }
        }
    }
}

#[test]
fn the_seed_decides_everything() {
    let off = |m: &mesh_core::TriMesh| {
        let mut buf = Vec::new();
        mesh_core::io::write_off(m, &mut buf).unwrap();
        buf
    };
    for c in Creature::ALL {
        let a = build(c, &params(3000)).unwrap();
        let b = build(c, &params(3000)).unwrap();
        assert_eq!(off(&a.null), off(&b.null), "{c}");
        for (p, q) in a.poses.iter().zip(&b.poses) {
            assert_eq!(off(p), off(q), "{c}");
        }
        let other = build(
            c,
            &CreatureParams {
                vertices: 3000,
                seed: 7,
                ..CreatureParams::default()
            },
        )
        .unwrap();
        assert_ne!(off(&a.null), off(&other.null), "{c}");
    }
}

#[test]
fn resolution_out_of_range_is_refused() {
    let e = build(Creature::Biped, &params(500))
        .unwrap_err()
        .to_string();
    assert!(e.contains("vertices") && e.contains("2000"), "{e}");
}

#[test]
fn a_permuted_copy_is_the_null_renumbered_with_its_mirror_map() {
    let params = CreatureParams {
        vertices: 3000,
        seed: 5,
        ..CreatureParams::default()
    };
    let p = creatures::permuted_copy(Creature::Quadruped, &params, 23).unwrap();
    assert_eq!(
        p.x,
        creatures::build(Creature::Quadruped, &params).unwrap().null
    );
    assert_eq!(p.y.n_vertices(), p.x.n_vertices());
    for (i, &o) in p.order.iter().enumerate() {
        assert_eq!(p.y.positions()[i], p.x.positions()[o as usize]);
    }
    for (v, &w) in p.sym.iter().enumerate() {
        assert_eq!(p.sym[w as usize] as usize, v);
        let (a, b) = (p.x.positions()[v], p.x.positions()[w as usize]);
        assert!(
            (a[0] + b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9,
            "{v}"
        );
    }
}

#[test]
fn the_biped_of_version_2_has_a_front_and_version_1_stays_as_it_was() {
    use creatures::Version;
    use mesh_core::symmetry::mirror_gap;
    let gaps = |version| {
        let b = build(
            Creature::Biped,
            &CreatureParams {
                version,
                ..params(3000)
            },
        )
        .unwrap();
        (
            b.null.n_vertices(),
            mirror_gap(&b.null, Axis::X),
            mirror_gap(&b.null, Axis::Z),
        )
    };
    let (n1, x1, z1) = gaps(Version::V1);
    let (n2, x2, z2) = gaps(Version::V2);
    eprintln!("biped v1: {n1} vertices, gaps x {x1:.3} z {z1:.3}; v2: {n2}, x {x2:.3} z {z2:.3}");
    // Version 1 as the default dataset had it (3,554 vertices, reflected
    // front to back 1.35 mean edges from itself).
    assert_eq!(n1, 3554);
    assert!((z1 - 1.35).abs() < 0.01, "{z1}");
    // Both exactly symmetric left to right; version 2 far from its
    // reflection front to back.
    assert!(x1 < 1e-9 && x2 < 1e-9, "{x1} {x2}");
    assert!(z2 >= 5.0, "{z2}");
}

#[test]
fn the_quadruped_of_version_3_has_a_head_and_version_2_stays_as_it_was() {
    use creatures::Version;
    use mesh_core::symmetry::mirror_gap;
    let built = |version| {
        build(
            Creature::Quadruped,
            &CreatureParams {
                version,
                ..params(3000)
            },
        )
        .unwrap()
    };
    let (v2, v3) = (built(Version::V2), built(Version::V3));
    let gaps = |b: &creatures::Built| (mirror_gap(&b.null, Axis::X), mirror_gap(&b.null, Axis::Z));
    let ((x2, z2), (x3, z3)) = (gaps(&v2), gaps(&v3));
    eprintln!(
        "quadruped v2: {} vertices, gaps x {x2:.3} z {z2:.3}; v3: {}, x {x3:.3} z {z3:.3}",
        v2.null.n_vertices(),
        v3.null.n_vertices()
    );
    // Version 2 as the default dataset had it (3,842 vertices, reflected
    // head to tail 1.30 mean edges from itself).
    assert_eq!(v2.null.n_vertices(), 3842);
    assert!((z2 - 1.30).abs() < 0.01, "{z2}");
    assert!(x2 < 1e-9 && x3 < 1e-9, "{x2} {x3}");
    // With a head, a deep chest and a thin tail it lies farther from its
    // reflection head to tail (1.74 mean edges).
    assert!(z3 > z2 + 0.4, "{z3}");
    // The same chains, so the poses still apply.
    assert_eq!(v2.poses.len(), v3.poses.len());
}

#[test]
fn the_zoo_holds_every_body_plan_and_its_seed_decides_it() {
    let plans: Vec<Plan> = (0..ZOO_SIZE).map(|i| Plan::new(2010, i)).collect();
    let count = |f: &dyn Fn(&Plan) -> bool| plans.iter().filter(|p| f(p)).count();
    assert_eq!(count(&|p| p.stance == Stance::Upright), 3);
    assert_eq!(count(&|p| p.leg_pairs == 2), 6);
    assert_eq!(count(&|p| p.leg_pairs == 3), 3);
    assert!(count(&|p| p.arms) >= 3);
    assert!(count(&|p| p.tail > 0) >= 1 && count(&|p| p.tail == 0) >= 1);
    let mut names: Vec<String> = plans.iter().map(Plan::name).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), ZOO_SIZE);
    // The same seed, the same member to the last bit; another seed, another.
    let p = params(3000);
    let (a, b) = (zoo::build(4, &p).unwrap(), zoo::build(4, &p).unwrap());
    assert_eq!(a.null, b.null);
    assert_eq!(a.poses, b.poses);
    let other = zoo::build(4, &CreatureParams { seed: 7, ..p }).unwrap();
    assert_ne!(a.null.positions(), other.null.positions());
    assert_ne!(Plan::new(2010, 4), Plan::new(7, 4));
}
