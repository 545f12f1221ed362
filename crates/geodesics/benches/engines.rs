//! Setup time and time per source of each engine on SHREC'10 dog0 (25,290
//! vertices) and TOSCA david0 (52,565) when `../shared/data` exists, and on a
//! generated 40,962-vertex icosphere always.
//!
//! Run: `cargo bench -p geodesics --bench engines`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use geodesics::{Engine, Method, Source};
use mesh_core::{TriMesh, shapes};
use std::time::Duration;

fn meshes() -> Vec<(String, TriMesh)> {
    let mut v = vec![("icosphere-40962".to_string(), shapes::icosphere(6, 100.0))];
    if let Some(d) = test_kit::data_dir(env!("CARGO_MANIFEST_DIR")) {
        for (name, file) in [
            ("dog0-25290", "shrec10/0002.null.0.off"),
            ("david0-52565", "tosca/david0.off"),
        ] {
            if let Ok(m) = mesh_core::io::read_mesh(d.join(file)) {
                v.push((name.to_string(), m));
            }
        }
    }
    v
}

fn bench(c: &mut Criterion) {
    let meshes = meshes();
    let methods = [Method::Dijkstra, Method::Fmm, Method::Heat];
    let mut setup = c.benchmark_group("geodesic-setup");
    setup
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for (name, m) in &meshes {
        let topo = m.topology();
        for method in methods {
            setup.bench_with_input(
                BenchmarkId::new(method.name(), name),
                &method,
                |b, &method| {
                    b.iter(|| Engine::new(method, m, &topo).expect("engine"));
                },
            );
        }
    }
    setup.finish();
    let mut per = c.benchmark_group("geodesic-per-source");
    per.sample_size(20).measurement_time(Duration::from_secs(8));
    for (name, m) in &meshes {
        let topo = m.topology();
        for method in methods {
            let e = Engine::new(method, m, &topo).expect("engine");
            let mut row = vec![0.0; m.n_vertices()];
            let mut s = 0u32;
            per.bench_with_input(BenchmarkId::new(method.name(), name), &method, |b, _| {
                b.iter(|| {
                    s = (s + 7919) % m.n_vertices() as u32;
                    e.distances(&[Source::Vertex(s)], &mut row)
                        .expect("distances");
                });
            });
        }
    }
    per.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
