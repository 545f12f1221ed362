//! k = 100 smallest eigenpairs of the cotangent Laplacian at about 50k vertices:
//! a generated bumpy torus (always) and TOSCA david0 (when ../shared/data exists).
//!
//! Run: `cargo bench -p mesh-core --bench spectrum`

use criterion::{Criterion, criterion_group, criterion_main};
use mesh_core::spectral::laplacian::{LaplacianKind, laplacian};
use mesh_core::spectral::spectrum::{SpectrumParams, eigenbasis};
use mesh_core::{TriMesh, shapes};
use std::time::Duration;

/// A 250 x 200 torus (50,000 vertices) with smooth bumps that break its symmetry.
fn bumpy_torus() -> TriMesh {
    let t = shapes::torus(250, 200, 60.0, 22.0);
    let p = t
        .positions()
        .iter()
        .map(|q| {
            let s =
                1.0 + 0.08 * (q[0] / 13.0).sin() * (q[1] / 17.0).cos() + 0.05 * (q[2] / 7.0).sin();
            [q[0] * s, q[1] * s, q[2] * s]
        })
        .collect();
    t.with_positions(p).expect("same vertex count")
}

fn bench(c: &mut Criterion) {
    let mut meshes = vec![("bumpy-torus-50000", bumpy_torus())];
    if let Some(d) = test_kit::data_dir(env!("CARGO_MANIFEST_DIR"))
        && let Ok(m) = mesh_core::io::read_mesh(d.join("tosca/david0.off"))
    {
        meshes.push(("david0-52565", m));
    }
    let mut g = c.benchmark_group("spectrum-k100-cotan");
    g.sample_size(10).measurement_time(Duration::from_secs(40));
    for (name, m) in &meshes {
        let topo = m.topology();
        let op = laplacian(m, &topo, LaplacianKind::Cotan).expect("valid mesh");
        let params = SpectrumParams::new(100);
        g.bench_function(*name, |b| {
            b.iter(|| eigenbasis(&op, &params).expect("converges"));
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
