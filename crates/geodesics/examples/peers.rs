//! The workspace's own code against the crates the design names or that
//! exist for the same job, on the project's real queries (docs/architecture.md,
//! "Dependencies"): `mesh_core::knn` against kiddo called directly (the cost
//! of its run-time dimension), Dijkstra and connected components against
//! petgraph's, the OBJ reader against tobj's vertex order.
//!
//! `cargo run --release -p geodesics --example peers [-- REPEATS]` prints the
//! median seconds of each over `REPEATS` runs (default 5) and checks that both
//! sides give the same answers. It uses the dog of the reference data (0002
//! and its first isometry) when `../shared/data` is present, else an
//! icosphere and a jittered copy.

#![allow(missing_docs, clippy::unwrap_used)]

use creatures::{Creature, CreatureParams};
use geodesics::{Dijkstra, Source};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use mesh_core::knn::NearestNeighbors;
use mesh_core::{LaplacianKind, Shape, TriMesh};
use petgraph::graph::{NodeIndex, UnGraph};
use std::time::Instant;

/// The median seconds of `repeats` runs of `f`, and its last result.
fn median<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats {
        let t = Instant::now();
        last = Some(f());
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], last.unwrap())
}

/// Rows of `dim` values as fixed-size points for kiddo.
fn fixed<const K: usize>(flat: &[f64]) -> Vec<[f64; K]> {
    flat.chunks_exact(K)
        .map(|c| c.try_into().unwrap())
        .collect()
}

/// The nearest-neighbour comparison in `K` dimensions: build on `points`,
/// answer every row of `queries` with `mesh_core::knn` (kiddo's tree behind
/// a run-time dimension, non-finite input screened) and with kiddo called
/// directly; counts the answers that differ and the queries whose nearest
/// distance is shared (where either may report another of the tied points).
fn knn<const K: usize>(label: &str, repeats: usize, points: &[f64], queries: &[f64]) {
    use rayon::prelude::*;
    let (own_build, own) = median(repeats, || NearestNeighbors::new(points, K));
    let (own_query, own_answers) = median(repeats, || own.nearest_batch(queries));
    let pts = fixed::<K>(points);
    let qs = fixed::<K>(queries);
    let (kiddo_build, tree) = median(repeats, || ImmutableKdTree::<f64, K>::new_from_slice(&pts));
    let (kiddo_query, kiddo_answers) = median(repeats, || {
        qs.par_iter()
            .map(|q| tree.nearest_one::<SquaredEuclidean>(q))
            .collect::<Vec<_>>()
    });
    let pairs = || own_answers.iter().zip(&kiddo_answers);
    let other_points = pairs().filter(|(a, b)| u64::from(a.0) != b.item).count();
    let other_distances = pairs().filter(|(a, b)| a.1 != b.distance).count();
    let tied = qs
        .par_iter()
        .filter(|q| {
            let two = tree.nearest_n::<SquaredEuclidean>(q, std::num::NonZero::new(2).unwrap());
            two.len() == 2 && two[0].distance == two[1].distance
        })
        .count();
    println!(
        "knn {label}: {} points, {} queries, {tied} with a shared nearest distance | mesh_core::knn build {own_build:.4} s, queries {own_query:.4} s | kiddo build {kiddo_build:.4} s, queries {kiddo_query:.4} s | {other_points} other points, {other_distances} other distances",
        points.len() / K,
        queries.len() / K,
    );
}

/// The mesh's edge graph for petgraph, weighted by edge length.
fn edge_graph(mesh: &TriMesh) -> UnGraph<(), f64> {
    let topo = mesh.topology();
    let p = mesh.positions();
    let mut g = UnGraph::<(), f64>::with_capacity(mesh.n_vertices(), topo.edges.len());
    for _ in 0..mesh.n_vertices() {
        g.add_node(());
    }
    for &[a, b] in &topo.edges {
        let d = mesh_core::geometry::dist(p[a as usize], p[b as usize]);
        g.add_edge(NodeIndex::new(a as usize), NodeIndex::new(b as usize), d);
    }
    g
}

fn graphs(repeats: usize, mesh: &TriMesh) {
    let topo = mesh.topology();
    let n = mesh.n_vertices();
    let own = Dijkstra::new(mesh, &topo);
    let (own_secs, own_row) = median(repeats, || {
        let mut row = vec![0.0; n];
        own.distances_until(&[Source::Vertex(0)], &mut row, &[])
            .unwrap();
        row
    });
    let g = edge_graph(mesh);
    let (pg_secs, pg_row) = median(repeats, || {
        petgraph::algo::dijkstra(&g, NodeIndex::new(0), None, |e| *e.weight())
    });
    let worst = (0..n)
        .map(|v| (own_row[v] - pg_row[&NodeIndex::new(v)]).abs())
        .fold(0.0, f64::max);
    println!(
        "dijkstra from one source, {n} vertices: own {own_secs:.4} s | petgraph {pg_secs:.4} s (graph built beforehand) | largest difference {worst:.2e}"
    );
    let (own_secs, own_count) = median(repeats, || mesh.topology().n_components());
    let (pg_secs, pg_count) = median(repeats, || {
        petgraph::algo::connected_components(&edge_graph(mesh))
    });
    println!(
        "components: own Topology::new (every table, components included) {own_secs:.4} s -> {own_count} | petgraph graph built + connected_components {pg_secs:.4} s -> {pg_count}"
    );
}

/// OBJ through mesh-core and through tobj: how many vertices tobj puts at
/// another index than the file's (a label file indexes the file's order).
fn obj_order(repeats: usize, mesh: &TriMesh) {
    let dir = std::env::temp_dir().join(format!("peers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("shape.obj");
    mesh_core::io::write_mesh(mesh, &path).unwrap();
    let (own_secs, own) = median(repeats, || mesh_core::io::read_mesh(&path).unwrap());
    for single_index in [true, false] {
        let opts = tobj::LoadOptions {
            triangulate: true,
            single_index,
            ..tobj::LoadOptions::default()
        };
        let (tobj_secs, models) = median(repeats, || tobj::load_obj(&path, &opts).unwrap().0);
        let m = &models[0].mesh;
        let moved = (0..m.positions.len() / 3)
            .filter(|&i| {
                let p = own.positions()[i];
                let q = &m.positions[3 * i..3 * i + 3];
                (0..3).any(|k| (p[k] as f32 - q[k]).abs() > 1e-5 * (1.0 + q[k].abs()))
            })
            .count();
        println!(
            "obj: {} vertices | own reader {own_secs:.4} s | tobj (single_index {single_index}) {tobj_secs:.4} s, {} vertices, {moved} at another index than in the file, positions as f32",
            own.n_vertices(),
            m.positions.len() / 3
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .map_or(5, |a| a.parse().expect("REPEATS is a number"));
    let data = test_kit::data_dir(env!("CARGO_MANIFEST_DIR"));
    let (x, y) = match data {
        Some(d) => {
            let dir = d.join("shrec10");
            (
                mesh_core::io::read_mesh(dir.join("0002.null.0.off")).unwrap(),
                mesh_core::io::read_mesh(dir.join("0002.isometry.1.off")).unwrap(),
            )
        }
        None => {
            let x = mesh_core::shapes::icosphere(6, 1.0);
            let jitter: Vec<[f64; 3]> = x
                .positions()
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let e = 1e-3 * ((i * 7919 % 1000) as f64 / 1000.0 - 0.5);
                    [p[0] + e, p[1] - e, p[2] + e]
                })
                .collect();
            let y = TriMesh::new(jitter, x.faces().to_vec()).unwrap();
            (x, y)
        }
    };
    println!(
        "X: {} vertices, Y: {} vertices, {repeats} repeats (median)",
        x.n_vertices(),
        y.n_vertices()
    );
    // 3-D: Y's vertices against X's (the closest-point projection's and the
    // mirror map's queries).
    let flat = |m: &TriMesh| -> Vec<f64> { m.positions().iter().flatten().copied().collect() };
    knn::<3>("3-D positions", repeats, &flat(&x), &flat(&y));
    // 16-D: commute-time-like spectral embeddings (SM's queries).
    let embed = |m: &TriMesh| -> Vec<f64> {
        let s = Shape::new("s", m.clone());
        let b = s.eigenbasis(LaplacianKind::Cotan, 17).unwrap();
        let n = m.n_vertices();
        let mut out = vec![0.0; n * 16];
        for c in 0..16 {
            let col = b.vectors.col(c + 1);
            let scale = 1.0 / b.values[c + 1].sqrt();
            for i in 0..n {
                out[i * 16 + c] = scale * col[i];
            }
        }
        out
    };
    knn::<16>("16-D spectral embedding", repeats, &embed(&x), &embed(&y));
    // 3-D on the default dataset's biped: its vertices reflected through the
    // centroid across each axis (mesh_core::symmetry's queries).
    let biped = creatures::build(Creature::Biped, &CreatureParams::default())
        .unwrap()
        .null;
    let points = flat(&biped);
    let n = biped.n_vertices() as f64;
    for axis in 0..3 {
        let plane = biped.positions().iter().map(|p| p[axis]).sum::<f64>() / n;
        let mut queries = points.clone();
        for q in queries.chunks_exact_mut(3) {
            q[axis] = 2.0 * plane - q[axis];
        }
        let label = format!("3-D default biped reflected across axis {axis}");
        knn::<3>(&label, repeats, &points, &queries);
    }
    graphs(repeats, &x);
    obj_order(repeats, &x);
}
