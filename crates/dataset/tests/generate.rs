//! The generator on small analytic shapes: every class's output is a valid
//! shape with valid labels and the properties its rule promises.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use dataset::{Class, NullShape, PairKey, Plan, generate, generate_one};
use mesh_core::geometry;
use mesh_core::{TriMesh, shapes};

fn sphere() -> NullShape {
    NullShape::new("icosphere", shapes::icosphere(3, 40.0)).unwrap()
}

fn torus() -> NullShape {
    NullShape::new("torus", shapes::torus(48, 16, 40.0, 12.0)).unwrap()
}

fn canonical(mut faces: Vec<[u32; 3]>) -> Vec<[u32; 3]> {
    for t in faces.iter_mut() {
        let r = (0..3).min_by_key(|&r| t[r]).unwrap();
        *t = [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
    }
    faces.sort();
    faces
}

fn relabelled_faces(m: &TriMesh, labels: &[u32]) -> Vec<[u32; 3]> {
    canonical(
        m.faces()
            .iter()
            .map(|t| t.map(|v| labels[v as usize]))
            .collect(),
    )
}

#[test]
fn every_output_has_valid_labels_and_a_shuffled_order() {
    for null in [sphere(), torus()] {
        let out = generate(&null, 7, None, 11).unwrap();
        assert_eq!(out.len(), 45);
        for t in &out {
            let n = t.mesh.n_vertices();
            assert_eq!(t.labels.len(), n, "{}", t.key);
            assert!(
                t.labels.iter().all(|&l| (l as usize) < null.n_vertices()),
                "{}",
                t.key
            );
            let topo = t.mesh.topology();
            assert!(
                topo.manifold().is_oriented_manifold(),
                "{}: {}",
                t.key,
                topo.manifold().describe()
            );
            assert_eq!(topo.n_surface_components(), 1, "{}", t.key);
            // Identity is far from the ground truth.
            let same = t
                .labels
                .iter()
                .enumerate()
                .filter(|(y, l)| **l == *y as u32)
                .count();
            assert!(
                same * 20 < n,
                "{}: {same} of {n} vertices keep their number",
                t.key
            );
        }
    }
}

#[test]
fn classes_that_keep_the_triangulation_give_back_the_null_faces() {
    let null = torus();
    let want = canonical(null.mesh.faces().to_vec());
    let out = generate(&null, 1, None, 3).unwrap();
    for t in out.iter().filter(|t| t.key.class.keeps_triangulation()) {
        assert_eq!(relabelled_faces(&t.mesh, &t.labels), want, "{}", t.key);
        // A bijection onto the null's vertices.
        let mut l = t.labels.clone();
        l.sort_unstable();
        assert!(
            l.iter().enumerate().all(|(i, &x)| x == i as u32),
            "{}",
            t.key
        );
    }
}

#[test]
fn holes_and_micro_holes_keep_the_surviving_vertices_in_place() {
    let null = sphere();
    let out = generate(&null, 1, None, 5).unwrap();
    let mut removed_before = 0;
    for t in out.iter().filter(|t| t.key.class == Class::Holes) {
        for (y, &x) in t.labels.iter().enumerate() {
            assert_eq!(
                t.mesh.positions()[y],
                null.mesh.positions()[x as usize],
                "{}",
                t.key
            );
        }
        // Each strength adds a hole at a new place: fewer vertices.
        let removed = null.n_vertices() - t.mesh.n_vertices();
        assert!(removed > removed_before, "{}: {removed} removed", t.key);
        removed_before = removed;
        let loops = t.mesh.topology().boundary_loops().len();
        assert_eq!(loops, usize::from(t.key.strength), "{}", t.key);
    }
    for t in out.iter().filter(|t| t.key.class == Class::MicroHoles) {
        assert_eq!(t.mesh.n_vertices(), null.n_vertices(), "{}", t.key);
        for (y, &x) in t.labels.iter().enumerate() {
            assert_eq!(t.mesh.positions()[y], null.mesh.positions()[x as usize]);
        }
        let faces_gone = null.mesh.n_faces() - t.mesh.n_faces();
        let loops = t.mesh.topology().boundary_loops().len();
        assert!(
            loops > 0 && faces_gone >= loops && faces_gone <= 3 * loops,
            "{}",
            t.key
        );
    }
}

#[test]
fn sampling_makes_a_new_triangulation_with_nearby_ground_truth() {
    let null = torus();
    for (k, frac) in [(1u8, 0.80), (3, 0.43), (5, 0.05)] {
        let key = PairKey {
            shape: 1,
            class: Class::Sampling,
            strength: k,
        };
        let plan = Plan::new(&null, 1, 9).unwrap();
        let t = generate_one(&null, &key, &plan, None, 9).unwrap();
        let n = t.mesh.n_vertices() as f64;
        let want = frac * null.n_vertices() as f64;
        assert!(
            (n - want).abs() <= 0.1 * want + 2.0,
            "strength {k}: {n} vertices, want {want}"
        );
        let mut on_null_vertex = 0;
        for (y, &x) in t.labels.iter().enumerate() {
            let d = geometry::dist(t.mesh.positions()[y], null.mesh.positions()[x as usize]);
            assert!(
                d <= 1.0 * null.h,
                "strength {k}: vertex {y} is {d} from its ground truth (h = {})",
                null.h
            );
            if d < 1e-9 * null.h {
                on_null_vertex += 1;
            }
        }
        // New positions, not a subset of the null's vertices.
        assert!(
            on_null_vertex * 10 < t.mesh.n_vertices(),
            "strength {k}: {on_null_vertex} vertices sit on null vertices"
        );
    }
}

#[test]
fn topology_welds_add_handles_and_keep_every_vertex() {
    let null = torus();
    let out = generate(&null, 1, None, 2).unwrap();
    let mut genus = Vec::new();
    for t in out.iter().filter(|t| t.key.class == Class::Topology) {
        assert_eq!(t.mesh.n_vertices(), null.n_vertices());
        genus.push(t.mesh.topology().genus().unwrap());
    }
    assert!(genus.iter().all(|&g| g > 1), "{genus:?}");
    assert!(
        genus.windows(2).all(|w| w[1] >= w[0]) && genus[4] > genus[0],
        "{genus:?}"
    );
}

#[test]
fn scale_noise_and_shot_noise_follow_their_parameters() {
    let null = sphere();
    let out = generate(&null, 1, None, 4).unwrap();
    let get = |c: Class, k: u8| {
        out.iter()
            .find(|t| t.key.class == c && t.key.strength == k)
            .unwrap()
    };
    let area = |t: &dataset::Transformed| t.mesh.area();
    for (k, f) in [(1u8, 0.5), (5, 2.0)] {
        let r = area(get(Class::Scale, k)) / null.area;
        assert!(
            (r - f * f).abs() < 1e-9 * f * f,
            "scale {k}: area ratio {r}"
        );
    }
    let displacement = |t: &dataset::Transformed| -> Vec<f64> {
        t.labels
            .iter()
            .enumerate()
            .map(|(y, &x)| geometry::dist(t.mesh.positions()[y], null.mesh.positions()[x as usize]))
            .collect()
    };
    let rms = |d: &[f64]| (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    // Isotropic Gaussian noise: E|d|^2 = 3 sigma^2.
    for k in [1u8, 4] {
        let sigma = dataset::params::NOISE_SIGMA * f64::from(k).sqrt() * null.h;
        let r = rms(&displacement(get(Class::Noise, k))) / (3f64.sqrt() * sigma);
        assert!((r - 1.0).abs() < 0.1, "noise {k}: rms ratio {r}");
    }
    for k in [1u8, 5] {
        let d = displacement(get(Class::ShotNoise, k));
        let moved: Vec<f64> = d.into_iter().filter(|&x| x > 0.0).collect();
        let want = ((f64::from(k) * dataset::params::SHOT_FRACTION * null.n_vertices() as f64)
            .round() as usize)
            .max(1);
        assert_eq!(moved.len(), want, "shot noise {k}");
        assert!(
            moved
                .iter()
                .all(|&x| x >= 5.0 * null.h - 1e-9 && x <= 10.0 * null.h),
            "shot noise {k}"
        );
    }
}

#[test]
fn same_seed_same_output_other_seed_other_output() {
    let null = sphere();
    let plan = Plan::new(&null, 1, 1).unwrap();
    for class in Class::ALL {
        let key = PairKey {
            shape: 1,
            class,
            strength: 3,
        };
        let a = generate_one(&null, &key, &plan, None, 1).unwrap();
        let b = generate_one(&null, &key, &plan, None, 1).unwrap();
        let c = generate_one(&null, &key, &Plan::new(&null, 1, 2).unwrap(), None, 2).unwrap();
        assert_eq!(a.mesh.positions(), b.mesh.positions(), "{key}");
        assert_eq!(a.mesh.faces(), b.mesh.faces(), "{key}");
        assert_eq!(a.labels, b.labels, "{key}");
        assert_ne!(a.labels, c.labels, "{key}");
    }
}

#[test]
fn bad_nulls_are_refused_with_the_reason() {
    // Too small.
    let e = NullShape::new("tiny", shapes::icosphere(1, 1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("tiny") && e.contains("at least"), "{e}");
    // Two components.
    let a = shapes::icosphere(3, 1.0);
    let mut p = a.positions().to_vec();
    let mut f = a.faces().to_vec();
    let off = p.len() as u32;
    p.extend(a.positions().iter().map(|q| [q[0] + 5.0, q[1], q[2]]));
    f.extend(a.faces().iter().map(|t| t.map(|v| v + off)));
    let two = TriMesh::new(p.clone(), f.clone()).unwrap();
    let e = NullShape::new("two.off", two).unwrap_err().to_string();
    assert!(e.contains("two.off") && e.contains("components"), "{e}");
    // Non-manifold: a face glued onto an interior edge.
    let t0 = f[0];
    p.push([0.0, 0.0, 9.0]);
    f.truncate(a.n_faces());
    p.truncate(a.n_vertices() + 1);
    let extra = (p.len() - 1) as u32;
    *p.last_mut().unwrap() = [0.0, 0.0, 9.0];
    f.push([t0[0], t0[1], extra]);
    let nm = TriMesh::new(p, f).unwrap();
    let e = NullShape::new("bad.off", nm).unwrap_err().to_string();
    assert!(e.contains("bad.off") && e.contains("manifold"), "{e}");
}

#[test]
fn synthetic_bends_are_nearly_isometric() {
    let null = torus();
    for k in dataset::STRENGTHS {
        let d = dataset::deform::bend(&null, k).unwrap();
        let c = dataset::deform::edge_length_change(&null, d.mesh.positions());
        let (mean, max) = (c.mean, c.max);
        // A thick shape (the torus is a quarter as thick as it is long): 3.3% at
        // strength 5; thinner bodies bend with less strain (dog0: 2.4%).
        assert!(mean < 0.04, "strength {k}: mean edge change {mean}");
        assert!(max < 0.5, "strength {k}: largest edge change {max}");
        // It does move the shape, more with strength.
        let moved = d
            .mesh
            .positions()
            .iter()
            .zip(null.mesh.positions())
            .map(|(a, b)| geometry::dist(*a, *b))
            .fold(0.0, f64::max);
        assert!(
            moved > 0.5 * f64::from(k) * null.h,
            "strength {k}: largest move {moved}"
        );
    }
}

/// The biped of the default dataset (version 2), whose welds bridge gaps
/// narrower than its faces, so that rings of faces other than the tubes
/// also pass through a handle.
fn default_biped() -> NullShape {
    let params = creatures::CreatureParams {
        vertices: 3000,
        seed: 2010,
        ..creatures::CreatureParams::default()
    };
    let built = creatures::build(creatures::Creature::Biped, &params).unwrap();
    NullShape::new("biped", built.null).unwrap()
}

#[test]
fn every_weld_is_found_as_a_tube_and_cut_back_to_the_null() {
    use mesh_core::handles::{extra_handles, without_tubes};
    for null in [torus(), default_biped()] {
        let topo_x = null.mesh.topology();
        let null_faces = canonical(null.mesh.faces().to_vec());
        let plan = Plan::new(&null, 1, 2010).unwrap();
        for strength in 1..=5 {
            let key = PairKey {
                shape: 1,
                class: Class::Topology,
                strength,
            };
            let t = generate_one(&null, &key, &plan, None, 2010).unwrap();
            let topo_y = t.mesh.topology();
            let extra = topo_y.genus().unwrap() - topo_x.genus().unwrap();
            let tubes = extra_handles(&topo_x, &t.mesh, &topo_y);
            assert_eq!(tubes.len() as i64, extra, "{} {key:?}", null.name);
            assert!(tubes.iter().all(|r| r.len() == 6), "{} {key:?}", null.name);
            // The cut shape's faces are the null's: only the tubes went.
            let cut = without_tubes(&t.mesh, &topo_y, &tubes).unwrap();
            assert_eq!(cut.topology().genus(), topo_x.genus());
            let kept = relabelled_faces(&cut, &t.labels);
            assert!(
                kept.iter().all(|f| null_faces.binary_search(f).is_ok()),
                "{} {key:?}",
                null.name
            );
        }
    }
}
