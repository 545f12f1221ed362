//! The unit sphere's Laplace-Beltrami spectrum: `l (l + 1)` with multiplicity
//! `2 l + 1`.

use mesh_core::shapes;
use mesh_core::spectral::laplacian::{LaplacianKind, laplacian};
use mesh_core::spectral::spectrum::{Solver, SpectrumParams, eigenbasis};

#[test]
fn icosphere_eigenvalues_approach_l_l_plus_1() {
    let m = shapes::icosphere(5, 1.0);
    assert_eq!(m.n_vertices(), 10_242);
    let t = m.topology();
    let op = laplacian(&m, &t, LaplacianKind::Cotan).unwrap();
    let b = eigenbasis(&op, &SpectrumParams::new(16)).unwrap();
    assert_eq!(b.solver, Solver::ShiftInvertLanczos);
    let mut i = 0;
    for l in 0..4usize {
        let exact = (l * (l + 1)) as f64;
        for _ in 0..(2 * l + 1) {
            let got = b.values[i];
            if l == 0 {
                assert!(got.abs() < 1e-9, "lambda_0 = {got}");
            } else {
                assert!(
                    (got - exact).abs() < 0.01 * exact,
                    "lambda_{i} = {got}, want {exact}"
                );
            }
            i += 1;
        }
    }
    assert!(b.max_residual < 1e-8);
    // M-orthonormal eigenvectors.
    for a in 0..16 {
        for c in 0..16 {
            let d: f64 = (0..op.n())
                .map(|v| b.vector(a)[v] * b.vector(c)[v] * op.mass[v])
                .sum();
            assert!((d - if a == c { 1.0 } else { 0.0 }).abs() < 1e-8);
        }
    }
}

#[test]
fn graph_laplacians_have_sorted_nonnegative_spectra() {
    let m = shapes::icosphere(4, 1.0);
    let t = m.topology();
    for kind in [LaplacianKind::Graph, LaplacianKind::GraphNormalized] {
        let op = laplacian(&m, &t, kind).unwrap();
        let b = eigenbasis(&op, &SpectrumParams::new(10)).unwrap();
        assert_eq!(b.values[0], 0.0);
        assert!(
            b.values.windows(2).all(|w| w[0] <= w[1] + 1e-12),
            "{kind:?}"
        );
        assert!(b.values[1] > 0.0);
        if kind == LaplacianKind::GraphNormalized {
            // The normalized Laplacian's spectrum lies in [0, 2].
            assert!(b.values.iter().all(|&v| v <= 2.0));
        }
        // l = 1 multiplicity 3 survives on the graph of a symmetric sphere.
        assert!(
            (b.values[1] - b.values[3]).abs() < 1e-6 * b.values[1],
            "{kind:?}: {:?}",
            b.values
        );
    }
}
