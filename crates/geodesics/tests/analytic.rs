//! Against exact answers: great-circle distances on spheres and Euclidean
//! distances on planes, at three resolutions each; symmetry and agreement
//! between engines.

use geodesics::{Engine, Method, Source};
use mesh_core::{TriMesh, geometry, shapes};

fn field(m: &TriMesh, method: Method, s: u32) -> Vec<f64> {
    let e = Engine::new(method, m, &m.topology()).expect("engine");
    let mut row = vec![0.0; m.n_vertices()];
    e.distances(&[Source::Vertex(s)], &mut row)
        .expect("distances");
    row
}

fn mean_relative_error(got: &[f64], exact: &[f64]) -> f64 {
    let (mut s, mut k) = (0.0, 0);
    for (g, e) in got.iter().zip(exact) {
        if *e > 1e-12 {
            s += (g - e).abs() / e;
            k += 1;
        }
    }
    s / k as f64
}

#[test]
fn sphere_error_shrinks_under_refinement() {
    let mut last = [f64::INFINITY; 2];
    for level in [3, 4, 5] {
        let m = shapes::icosphere(level, 1.0);
        let p0 = m.positions()[0];
        let exact: Vec<f64> = m
            .positions()
            .iter()
            .map(|q| geometry::dot(*q, p0).clamp(-1.0, 1.0).acos())
            .collect();
        for (i, method) in [Method::Fmm, Method::Heat].into_iter().enumerate() {
            let err = mean_relative_error(&field(&m, method, 0), &exact);
            eprintln!(
                "icosphere level {level} ({} vertices) {}: {:.4}%",
                m.n_vertices(),
                method.name(),
                100.0 * err
            );
            assert!(
                err < last[i],
                "{method:?} level {level}: {err} not below {}",
                last[i]
            );
            last[i] = err;
        }
    }
    // At 10,242 vertices both are within 1% of the great-circle distance.
    assert!(last[0] < 0.01 && last[1] < 0.01, "{last:?}");
}

#[test]
fn plane_error_shrinks_under_refinement_for_heat_and_is_nil_for_fmm() {
    let mut last = f64::INFINITY;
    for n in [16, 32, 64] {
        let m = shapes::grid(n, n, 2.0 / n as f64);
        let c = (n / 2) * (n + 1) + n / 2;
        let pc = m.positions()[c];
        let exact: Vec<f64> = m
            .positions()
            .iter()
            .map(|q| geometry::dist(*q, pc))
            .collect();
        let fmm = mean_relative_error(&field(&m, Method::Fmm, c as u32), &exact);
        assert!(fmm < 1e-12, "fmm on a {n}x{n} grid: {fmm}");
        let heat = mean_relative_error(&field(&m, Method::Heat, c as u32), &exact);
        eprintln!("grid {n}x{n} heat: {:.4}%", 100.0 * heat);
        assert!(heat < last, "heat {n}: {heat} not below {last}");
        last = heat;
    }
}

/// Mean and largest `|d(a,b) - d(b,a)| / max` over the pairs of a spread-out
/// set of vertices.
fn asymmetry(m: &TriMesh, method: Method) -> (f64, f64) {
    let sources: Vec<u32> = (0..m.n_vertices() as u32).step_by(97).collect();
    let rows: Vec<Vec<f64>> = sources.iter().map(|&s| field(m, method, s)).collect();
    let (mut sum, mut worst, mut k) = (0.0, 0.0f64, 0);
    for (i, &a) in sources.iter().enumerate() {
        for (j, &b) in sources.iter().enumerate().skip(i + 1) {
            let (dab, dba) = (rows[i][b as usize], rows[j][a as usize]);
            let r = (dab - dba).abs() / dab.max(dba);
            sum += r;
            worst = worst.max(r);
            k += 1;
        }
    }
    (sum / k as f64, worst)
}

#[test]
fn distances_are_nearly_symmetric_and_engines_agree() {
    let m = shapes::icosphere(4, 1.0);
    // (method, bound on the mean, bound on the largest asymmetry)
    for (method, mean_bound, worst_bound) in [
        (Method::Dijkstra, 1e-12, 1e-12),
        (Method::Fmm, 0.005, 0.02),
        (Method::Heat, 0.005, 0.05),
    ] {
        let (mean, worst) = asymmetry(&m, method);
        eprintln!(
            "{} asymmetry: mean {mean:.2e}, largest {worst:.2e}",
            method.name()
        );
        assert!(
            mean <= mean_bound && worst <= worst_bound,
            "{method:?}: mean {mean}, largest {worst}"
        );
    }
    let f = field(&m, Method::Fmm, 0);
    let h = field(&m, Method::Heat, 0);
    let d = field(&m, Method::Dijkstra, 0);
    assert!(mean_relative_error(&h, &f) < 0.02);
    for v in 1..m.n_vertices() {
        // Edge paths are never shorter than the surface geodesic.
        assert!(
            d[v] >= 0.999 * f[v],
            "vertex {v}: dijkstra {} < fmm {}",
            d[v],
            f[v]
        );
    }
}
