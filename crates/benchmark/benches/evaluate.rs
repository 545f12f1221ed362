//! Evaluation cost on TOSCA david0 (52,565 vertices) against david1: one
//! dense correspondence with S = 512, from a cold field cache (fast-marching
//! setup and 512 fields) and from a warm one (a second method on the same
//! pair); and the exact measure of every vertex for a map near the truth
//! (each vertex sent to a neighbour of its truth) and for one wrong almost
//! everywhere (which passes the work budget and falls back to its sample).
//! Needs `../shared/data`; without it the benchmark does nothing.

#![allow(missing_docs, clippy::unwrap_used)]

use benchmark::{EvalSamples, Evaluator, FieldCache};
use criterion::{Criterion, criterion_group, criterion_main};
use geodesics::Method;
use mesh_core::Correspondence;

fn bench(c: &mut Criterion) {
    let Some(data) = test_kit::data_dir(env!("CARGO_MANIFEST_DIR")) else {
        return;
    };
    let x = mesh_core::io::read_mesh(data.join("tosca/david0.off")).unwrap();
    let y = mesh_core::io::read_mesh(data.join("tosca/david1.off")).unwrap();
    let sym = dataset::layout::symmetry_of(&x).unwrap();
    let labels: Vec<u32> = (0..y.n_vertices() as u32).collect();
    // Some map: each vertex to its mirror twin's neighbour index.
    let map: Vec<u32> = labels
        .iter()
        .map(|&v| sym[((v + 7) as usize) % labels.len()])
        .collect();
    let corr = Correspondence::dense(&map);
    let sample = Evaluator::sample(&y, EvalSamples::Count(512)).unwrap();
    let mut g = c.benchmark_group("evaluate-david0-s512");
    g.sample_size(10);
    g.bench_function("cold", |b| {
        b.iter(|| {
            let f = FieldCache::new(&x, Method::Fmm, benchmark::fields::DEFAULT_BUDGET).unwrap();
            let e = Evaluator::new(x.clone(), sym.clone(), f).unwrap();
            e.score(&y, &labels, &corr, &sample).unwrap()
        })
    });
    let f = FieldCache::new(&x, Method::Fmm, benchmark::fields::DEFAULT_BUDGET).unwrap();
    let e = Evaluator::new(x.clone(), sym.clone(), f).unwrap();
    e.score(&y, &labels, &corr, &sample).unwrap();
    g.bench_function("warm", |b| {
        b.iter(|| e.score(&y, &labels, &corr, &sample).unwrap())
    });
    g.finish();

    let topo = x.topology();
    let near: Vec<u32> = labels
        .iter()
        .map(|&v| topo.vertex_neighbors.row(v as usize)[0])
        .collect();
    let near = Correspondence::dense(&near);
    let mut g = c.benchmark_group("evaluate-david0-exact");
    g.sample_size(10);
    for (name, c) in [("near-truth", &near), ("wrong", &corr)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                e.score_pair(&y, &labels, &[c], EvalSamples::All)
                    .unwrap()
                    .pop()
                    .unwrap()
                    .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
