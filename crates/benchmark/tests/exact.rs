//! The exact measure of dense maps against a brute-force computation from
//! every vertex's whole field, its bound, and its fallback estimate.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::{EvalSamples, Evaluation, Evaluator, FieldCache, Score};
use geodesics::{Engine, Method};
use mesh_core::{Correspondence, TriMesh, shapes, symmetry};
use rand::{Rng, SeedableRng};

/// `D` by its definition, with the whole field of every vertex.
fn brute_force(x: &TriMesh, sym: &[u32], labels: &[u32], map: &[u32]) -> f64 {
    let topo = x.topology();
    let engine = Engine::new(Method::Fmm, x, &topo).unwrap();
    let n = x.n_vertices();
    let sources: Vec<u32> = (0..n as u32).collect();
    let rows = std::sync::Mutex::new(vec![Vec::new(); n]);
    engine
        .rows(&sources, |i, row| rows.lock().unwrap()[i] = row.to_vec())
        .unwrap();
    let rows = rows.into_inner().unwrap();
    let (mut direct, mut symmetric) = (0.0, 0.0);
    for (y, &x_k) in map.iter().enumerate() {
        let g = labels[y] as usize;
        direct += rows[g][x_k as usize];
        symmetric += rows[g][sym[x_k as usize] as usize];
    }
    direct.min(symmetric) / map.len() as f64
}

fn evaluator(x: &TriMesh, sym: &[u32], budget: Option<u64>) -> Evaluator {
    let f = FieldCache::new(x, Method::Fmm, 1 << 26).unwrap();
    let e = Evaluator::new(x.clone(), sym.to_vec(), f).unwrap();
    match budget {
        Some(b) => e.with_work_budget(b),
        None => e,
    }
}

fn exact(e: &Evaluator, y: &TriMesh, labels: &[u32], map: &[u32]) -> Score {
    e.score_pair(y, labels, &[&Correspondence::dense(map)], EvalSamples::All)
        .unwrap()
        .pop()
        .unwrap()
        .unwrap()
}

fn sphere() -> (TriMesh, Vec<u32>) {
    let x = shapes::icosphere(3, 1.0);
    let sym = symmetry::mirror_map(&x, Some(symmetry::Axis::X), 0.0)
        .unwrap()
        .map;
    (x, sym)
}

/// Each vertex's image moved up to `hops` random steps along edges.
fn perturbed(x: &TriMesh, truth: &[u32], hops: usize, seed: u64) -> Vec<u32> {
    let topo = x.topology();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    truth
        .iter()
        .map(|&t| {
            let mut v = t;
            for _ in 0..rng.random_range(0..=hops) {
                let nb = topo.vertex_neighbors.row(v as usize);
                v = nb[rng.random_range(0..nb.len())];
            }
            v
        })
        .collect()
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn exact_d_on_a_sphere_equals_the_brute_force() {
    let (x, sym) = sphere();
    let labels: Vec<u32> = (0..x.n_vertices() as u32).collect();
    let e = evaluator(&x, &sym, None);
    for (hops, seed) in [(0, 1), (1, 2), (3, 3), (12, 4)] {
        let map = perturbed(&x, &labels, hops, seed);
        let s = exact(&e, &x, &labels, &map);
        let want = brute_force(&x, &sym, &labels, &map);
        assert!(
            relative(s.d, want) < 1e-12,
            "hops {hops}: {} vs {want}",
            s.d
        );
        assert_eq!(s.m, x.n_vertices());
        assert!(matches!(s.evaluation, Some(Evaluation::Exact { .. })));
    }
    // The mirror map scores zero through the symmetric reading.
    let s = exact(&e, &x, &labels, &sym);
    assert_eq!(s.d, 0.0);
    assert!(s.symmetric);
}

#[test]
fn exact_d_on_a_permuted_copy_equals_the_brute_force() {
    let params = creatures::CreatureParams {
        vertices: 2000,
        seed: 3,
        ..creatures::CreatureParams::default()
    };
    let p = creatures::permuted_copy(creatures::Creature::Biped, &params, 11).unwrap();
    // Vertex i of Y is vertex order[i] of X: that is the ground truth.
    let labels = p.order.clone();
    let e = evaluator(&p.x, &p.sym, None);
    for (hops, seed) in [(2, 5), (6, 6)] {
        let map = perturbed(&p.x, &labels, hops, seed);
        let s = exact(&e, &p.y, &labels, &map);
        let want = brute_force(&p.x, &p.sym, &labels, &map);
        assert!(relative(s.d, want) < 1e-12, "{} vs {want}", s.d);
    }
    // The truth itself: D = 0 and every point within every radius.
    let s = exact(&e, &p.y, &labels, &labels);
    assert_eq!(s.d, 0.0);
    assert!(s.curve.iter().all(|&c| c == 1.0), "{:?}", s.curve);
}

#[test]
fn the_bound_stops_the_other_reading_without_changing_d() {
    let (x, sym) = sphere();
    let labels: Vec<u32> = (0..x.n_vertices() as u32).collect();
    let map = perturbed(&x, &labels, 2, 9);
    let s = exact(&evaluator(&x, &sym, None), &x, &labels, &map);
    let Some(Evaluation::Exact {
        other_bounded,
        fields,
        ..
    }) = s.evaluation
    else {
        panic!("{:?}", s.evaluation)
    };
    // A near-truth map: the mirror reading is dismissed by its bound, with
    // fields from one reading's sources only.
    assert!(other_bounded);
    assert_eq!(fields, x.n_vertices());
    assert!(s.symmetric_mean > s.d);
    assert!(relative(s.d, brute_force(&x, &sym, &labels, &map)) < 1e-12);
    // The sampled reading of the same map reads both in full, and agrees
    // on the chosen one.
    let sampled = evaluator(&x, &sym, None)
        .score_pair(
            &x,
            &labels,
            &[&Correspondence::dense(&map)],
            EvalSamples::Count(x.n_vertices()),
        )
        .unwrap()
        .pop()
        .unwrap()
        .unwrap();
    assert!(relative(sampled.d, s.d) < 1e-6, "{} vs {}", sampled.d, s.d);
}

#[test]
fn the_fallback_standard_error_covers_the_exact_value() {
    let x = shapes::icosphere(4, 1.0);
    let sym = symmetry::mirror_map(&x, Some(symmetry::Axis::X), 0.0)
        .unwrap()
        .map;
    let labels: Vec<u32> = (0..x.n_vertices() as u32).collect();
    let full = evaluator(&x, &sym, None);
    // A budget of one vertex: every map falls back to the sample.
    let tight = evaluator(&x, &sym, Some(1));
    let trials = 40;
    let mut covered = 0;
    for t in 0..trials {
        let map = perturbed(&x, &labels, 4 + 2 * (t % 5), 100 + t as u64);
        let want = exact(&full, &x, &labels, &map).d;
        let est = exact(&tight, &x, &labels, &map);
        let Some(Evaluation::Estimated {
            samples,
            standard_error,
            ..
        }) = est.evaluation
        else {
            panic!("{:?}", est.evaluation)
        };
        assert_eq!(samples, benchmark::measure::FALLBACK_SAMPLES);
        assert!(standard_error > 0.0 && standard_error.is_finite());
        eprintln!(
            "exact {want:.5}, estimate {:.5} +- {standard_error:.5}",
            est.d
        );
        if (est.d - want).abs() <= 1.96 * standard_error {
            covered += 1;
        }
    }
    // 95% intervals: at least 34 of 40 (a binomial tail below 1% at 95%).
    assert!(covered >= 34, "covered {covered} of {trials}");
}
