//! Accuracy against the exact polyhedral geodesics (MMP) of
//! `../shared/data/geodesics-exact`; skipped when the data is absent. Both
//! meshes are held to the goals of issue 3: fast marching 1%, heat 2.5%.

#![allow(clippy::unwrap_used)] // test helpers: a failed read is a failed test

use geodesics::{Engine, Method, Source};
use mesh_core::io;

fn data() -> Option<std::path::PathBuf> {
    test_kit::data_dir(env!("CARGO_MANIFEST_DIR"))
}

fn read_column(p: &std::path::Path) -> Vec<f64> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| l.trim().parse::<f64>().unwrap())
        .collect()
}

/// Mean over vertices (source excluded) of |d - exact| / exact.
fn mean_relative_error(got: &[f64], exact: &[f64]) -> f64 {
    let mut s = 0.0;
    let mut k = 0;
    for (g, e) in got.iter().zip(exact) {
        if *e > 0.0 {
            s += (g - e).abs() / e;
            k += 1;
        }
    }
    s / k as f64
}

fn errors(
    mesh_file: &str,
    sources: &[u32],
    prefix: &str,
    methods: &[Method],
) -> Option<Vec<(Method, f64)>> {
    let d = data()?;
    let m = io::read_mesh(d.join(mesh_file)).unwrap();
    let t = m.topology();
    let mut out = Vec::new();
    for method in methods.iter().copied() {
        let e = Engine::new(method, &m, &t).unwrap();
        let mut total = 0.0;
        for &s in sources {
            let exact = read_column(&d.join(format!("geodesics-exact/{prefix}-exact-src{s}.txt")));
            let mut row = vec![0.0; m.n_vertices()];
            e.distances(&[Source::Vertex(s)], &mut row).unwrap();
            total += mean_relative_error(&row, &exact);
        }
        let err = total / sources.len() as f64;
        eprintln!(
            "{mesh_file} {}: mean relative error {:.4}%",
            method.name(),
            100.0 * err
        );
        out.push((method, err));
    }
    Some(out)
}

#[test]
fn dog0_fast_marching_and_heat_are_accurate() {
    let methods = [Method::Fmm, Method::Heat, Method::Dijkstra];
    let Some(errs) = errors(
        "shrec10/0002.null.0.off",
        &[0, 5000, 20000],
        "dog0",
        &methods,
    ) else {
        return;
    };
    for (m, e) in errs {
        match m {
            Method::Fmm => assert!(e <= 0.01, "fmm {e}"),
            Method::Heat => assert!(e <= 0.025, "heat {e}"),
            Method::Dijkstra => assert!(e > 0.01, "dijkstra {e}"),
        }
    }
}

#[test]
fn david0_fast_marching_and_heat_are_accurate() {
    let methods = [Method::Fmm, Method::Heat, Method::Dijkstra];
    let Some(errs) = errors("tosca/david0.off", &[0, 30000], "david0", &methods) else {
        return;
    };
    for (m, e) in errs {
        match m {
            Method::Fmm => assert!(e <= 0.01, "fmm {e}"),
            Method::Heat => assert!(e <= 0.025, "heat {e}"),
            Method::Dijkstra => assert!(e > 0.01, "dijkstra {e}"),
        }
    }
}
