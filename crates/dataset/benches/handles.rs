//! The search for a welded shape's extra handles and the cut shape
//! (`mesh_core::handles`), on the topology class at strength 5: the default
//! biped (always) and TOSCA david0 at 52,565 vertices (when ../shared/data
//! exists). Each iteration starts from a fresh topology, as a pair does.
//!
//! Run: `cargo bench -p dataset --bench handles`

use criterion::{Criterion, criterion_group, criterion_main};
use dataset::{Class, NullShape, PairKey, Plan, generate_one};
use mesh_core::handles::{extra_handles, without_tubes};
use std::time::Duration;

fn welded(null: &NullShape) -> mesh_core::TriMesh {
    let plan = Plan::new(null, 1, 2010).expect("a plan");
    let key = PairKey {
        shape: 1,
        class: Class::Topology,
        strength: 5,
    };
    generate_one(null, &key, &plan, None, 2010)
        .expect("a welded shape")
        .mesh
}

fn bench(c: &mut Criterion) {
    let params = creatures::CreatureParams {
        vertices: 3000,
        seed: 2010,
        ..creatures::CreatureParams::default()
    };
    let biped = creatures::build(creatures::Creature::Biped, &params).expect("the biped");
    let mut nulls = vec![("biped-4322", biped.null)];
    if let Some(d) = test_kit::data_dir(env!("CARGO_MANIFEST_DIR"))
        && let Ok(m) = mesh_core::io::read_mesh(d.join("tosca/david0.off"))
    {
        nulls.push(("david0-52565", m));
    }
    let mut g = c.benchmark_group("handles-topology-5");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for (name, mesh) in nulls {
        let null = NullShape::new(name, mesh).expect("a null");
        let y = welded(&null);
        let topo_x = null.mesh.topology();
        g.bench_function(name, |b| {
            b.iter(|| {
                let topo_y = y.topology();
                let tubes = extra_handles(&topo_x, &y, &topo_y);
                without_tubes(&y, &topo_y, &tubes).expect("a cut shape")
            });
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
