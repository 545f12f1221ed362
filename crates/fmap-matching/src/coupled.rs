//! Coupled two-way refinement in the manner of Discrete Optimization for
//! Shape Matching (Ren, Melzi, Wonka, Ovsjanikov, SGP 2021): the point maps
//! `T21` (Y to X) and `T12` (X to Y) and the functional maps `C12`
//! (coefficients on X to coefficients on Y) and `C21` solved together by
//! block-coordinate descent on one energy.
//!
//! With `Phi_X, Phi_Y` mass-orthonormal, `L_X, L_Y` the eigenvalues over the
//! largest (diagonal), and sums over vertices weighted by the mass,
//!
//! ```text
//! E = sum_y  w_o |Phi_Y(y) - Phi_X(T21 y) C12^T|^2      orthogonality (ZoomOut)
//!          + w_b |Phi_Y(y) - Phi_X(T21 y) C21|^2        bijectivity
//!          + w_p |Phi_Y(y) C12 - Phi_X(T21 y)|^2        properness
//!          + w_l |Phi_Y(y) L_Y C12 - Phi_X(T21 y) L_X|^2  Laplacian commutativity
//!   + the same over x with X and Y, 12 and 21 exchanged.
//! ```
//!
//! The map step: each `T21 y` is the nearest neighbour of the stacked query
//! `[Phi_Y, Phi_Y, Phi_Y C12, Phi_Y L_Y C12](y)` (each part times the square
//! root of its weight) among `[Phi_X C12^T, Phi_X C21, Phi_X, Phi_X L_X](x)`,
//! searched in the window of the current image ([`crate::dense`]; the
//! current image is in it, so the step never raises `E`), and likewise for
//! `T12`. The map step: `E` is quadratic in `C12` given the maps, its
//! minimum solves the Sylvester equation `P C12 + C12 Q = R` with
//!
//! ```text
//! P = w_p I + w_l L_Y^2 + w_b D^T M_X D,    D = Phi_Y[T12]
//! Q = w_o B^T M_Y B,                          B = Phi_X[T21]
//! R = (w_o + w_p) Phi_Y^T M_Y B + w_l L_Y Phi_Y^T M_Y B L_X + w_b D^T M_X Phi_X
//! ```
//!
//! solved exactly through the eigenvectors of `P` and `Q` (both symmetric,
//! `P` positive definite), `O(k^3)`; `C21` the same way. Neither step can
//! raise `E` ([`refine`] returns it after each round).

use crate::dense::{Windows, nearest_in_windows};
use crate::rows_of;
use crate::{FmParams, Prepared};
use faer::{Mat, MatRef, Side};
use mesh_core::MatchError;

/// Weights of the energy's terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// Orthogonality (ZoomOut's term).
    pub orthogonality: f64,
    /// Bijectivity.
    pub bijectivity: f64,
    /// Properness.
    pub properness: f64,
    /// Laplacian commutativity.
    pub laplacian: f64,
}

/// One shape as the refinement sees it.
pub struct ShapeBasis<'a> {
    /// `n x k` eigenfunctions, mass-orthonormal.
    pub phi: MatRef<'a, f64>,
    /// Mass of each vertex (summing to 1 with `phi` orthonormal).
    pub mass: &'a [f64],
    /// The `k` eigenvalues over the largest of them.
    pub lambda: Vec<f64>,
    /// The windows the map into this shape searches.
    pub windows: Windows<'a>,
}

/// The maps being refined.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Coefficients on X to coefficients on Y (`Phi_Y C12 ~ Phi_X[T21]`).
    pub c12: Mat<f64>,
    /// Coefficients on Y to coefficients on X.
    pub c21: Mat<f64>,
    /// Each vertex of Y to a vertex of X.
    pub t21: Vec<u32>,
    /// Each vertex of X to a vertex of Y.
    pub t12: Vec<u32>,
}

/// `m` with column `j` scaled by `d[j]`.
fn scale_columns(m: MatRef<'_, f64>, d: &[f64]) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] * d[j])
}

/// The stacked embeddings of the map `from -> to`.
struct Embedding {
    /// Queries of `from`'s vertices, row-major.
    q: Vec<f64>,
    /// Database of `to`'s vertices, row-major.
    d: Vec<f64>,
    /// Columns of both (0 if every weight is 0).
    width: usize,
}

/// The embeddings of the map `from -> to`, stacked by rows: the queries of
/// `from`'s vertices and the database of `to`'s, each `n x (parts * k)`
/// with one part per term of nonzero weight. `c_to_from` maps coefficients
/// on `to` to coefficients on `from` (`Phi_from c_to_from ~ Phi_to[T]`),
/// `c_from_to` the other way.
fn embeddings(
    from: &ShapeBasis<'_>,
    to: &ShapeBasis<'_>,
    c_to_from: &Mat<f64>,
    c_from_to: &Mat<f64>,
    w: &Weights,
) -> Embedding {
    let k = c_to_from.nrows();
    let pf = from.phi.subcols(0, k);
    let pt = to.phi.subcols(0, k);
    let mut q_parts = Vec::new();
    let mut d_parts = Vec::new();
    if w.orthogonality > 0.0 {
        let s = faer::Scale(w.orthogonality.sqrt());
        q_parts.push(pf.to_owned() * s);
        d_parts.push((pt * c_to_from.transpose()) * s);
    }
    if w.bijectivity > 0.0 {
        let s = faer::Scale(w.bijectivity.sqrt());
        q_parts.push(pf.to_owned() * s);
        d_parts.push((pt * c_from_to) * s);
    }
    if w.properness > 0.0 {
        let s = faer::Scale(w.properness.sqrt());
        q_parts.push((pf * c_to_from) * s);
        d_parts.push(pt.to_owned() * s);
    }
    if w.laplacian > 0.0 {
        let s = faer::Scale(w.laplacian.sqrt());
        q_parts.push((scale_columns(pf, &from.lambda) * c_to_from) * s);
        d_parts.push(scale_columns(pt, &to.lambda) * s);
    }
    let stack = |parts: &[Mat<f64>]| -> Vec<f64> {
        let n = parts.first().map_or(0, |p| p.nrows());
        let r: Vec<Vec<f64>> = parts.iter().map(|p| rows_of(p.as_ref())).collect();
        let mut out = Vec::with_capacity(n * parts.len() * k);
        for i in 0..n {
            for p in &r {
                out.extend_from_slice(&p[i * k..(i + 1) * k]);
            }
        }
        out
    };
    Embedding {
        q: stack(&q_parts),
        d: stack(&d_parts),
        width: q_parts.len() * k,
    }
}

/// The part of `E` summed over the vertices of `from` (weights `mass`),
/// mapped by `map` through their embedding `e`.
fn half_energy(e: &Embedding, mass: &[f64], map: &[u32]) -> f64 {
    let w = e.width;
    if w == 0 {
        return 0.0;
    }
    map.iter()
        .enumerate()
        .map(|(v, &u)| {
            let a = &e.q[v * w..(v + 1) * w];
            let b = &e.d[u as usize * w..(u as usize + 1) * w];
            mass[v] * a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>()
        })
        .sum()
}

/// Both directions' embeddings of `s`: `(Y -> X, X -> Y)`.
fn both_embeddings(
    x: &ShapeBasis<'_>,
    y: &ShapeBasis<'_>,
    s: &State,
    w: &Weights,
) -> (Embedding, Embedding) {
    rayon::join(
        || embeddings(y, x, &s.c12, &s.c21, w),
        || embeddings(x, y, &s.c21, &s.c12, w),
    )
}

/// The energy of `s` from its embeddings.
fn energy_of(x: &ShapeBasis<'_>, y: &ShapeBasis<'_>, s: &State, e: &(Embedding, Embedding)) -> f64 {
    half_energy(&e.0, y.mass, &s.t21) + half_energy(&e.1, x.mass, &s.t12)
}

/// The energy `E` of `s`.
pub fn energy(x: &ShapeBasis<'_>, y: &ShapeBasis<'_>, s: &State, w: &Weights) -> f64 {
    energy_of(x, y, s, &both_embeddings(x, y, s, w))
}

/// The map step of the vertices of one shape into `to`, through their
/// embedding `e`, from `map`.
fn map_step(e: &Embedding, to: &ShapeBasis<'_>, map: &[u32]) -> Vec<u32> {
    if e.width == 0 {
        return map.to_vec();
    }
    nearest_in_windows(&e.q, &e.d, e.width, map, &to.windows).0
}

/// The rows `map` of `m` (its first `k` columns).
fn gather(m: MatRef<'_, f64>, map: &[u32], k: usize) -> Mat<f64> {
    Mat::from_fn(map.len(), k, |v, j| m[(map[v] as usize, j)])
}

/// `A^T M B` for `A`, `B` with rows over the vertices of weights `mass`.
fn weighted_product(a: MatRef<'_, f64>, mass: &[f64], b: MatRef<'_, f64>) -> Mat<f64> {
    let am = Mat::from_fn(a.nrows(), a.ncols(), |v, j| a[(v, j)] * mass[v]);
    am.transpose() * b
}

/// The `C` step for `c_to_from` (`Phi_from C ~ Phi_to[T_from_to]`): the
/// exact minimizer of `E` over it, maps fixed.
fn c_step(
    from: &ShapeBasis<'_>,
    to: &ShapeBasis<'_>,
    t_from_to: &[u32],
    t_to_from: &[u32],
    k: usize,
    w: &Weights,
) -> Result<Mat<f64>, MatchError> {
    let pf = from.phi.subcols(0, k);
    let pt = to.phi.subcols(0, k);
    // B = Phi_to[T_from_to] (rows over `from`), D = Phi_from[T_to_from]
    // (rows over `to`).
    let b = gather(pt, t_from_to, k);
    let d = gather(pf, t_to_from, k);
    let atmb = weighted_product(pf, from.mass, b.as_ref());
    let btmb = weighted_product(b.as_ref(), from.mass, b.as_ref());
    let dtmd = weighted_product(d.as_ref(), to.mass, d.as_ref());
    let dtm_phi = weighted_product(d.as_ref(), to.mass, pt);
    let lf = &from.lambda[..k];
    let lt = &to.lambda[..k];
    let p = Mat::from_fn(k, k, |i, j| {
        let diagonal = if i == j {
            w.properness + w.laplacian * lf[i] * lf[i]
        } else {
            0.0
        };
        diagonal + w.bijectivity * dtmd[(i, j)]
    });
    let q = Mat::from_fn(k, k, |i, j| w.orthogonality * btmb[(i, j)]);
    let r = Mat::from_fn(k, k, |i, j| {
        (w.orthogonality + w.properness) * atmb[(i, j)]
            + w.laplacian * lf[i] * atmb[(i, j)] * lt[j]
            + w.bijectivity * dtm_phi[(i, j)]
    });
    sylvester(&p, &q, &r)
}

/// The solution of `P X + X Q = R` for symmetric `P` (positive definite)
/// and `Q` (positive semi-definite).
pub fn sylvester(p: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>) -> Result<Mat<f64>, MatchError> {
    let failed = |e| MatchError::SolverFailed {
        what: "the coupled refinement's eigenproblem",
        detail: format!("{e:?}"),
    };
    let ep = p.self_adjoint_eigen(Side::Lower).map_err(failed)?;
    let eq = q.self_adjoint_eigen(Side::Lower).map_err(failed)?;
    let (u, v) = (ep.U(), eq.U());
    let (dp, dq) = (ep.S(), eq.S());
    let mut t = u.transpose() * r * v;
    for i in 0..t.nrows() {
        for j in 0..t.ncols() {
            let s = dp[i] + dq[j];
            t[(i, j)] = if s.abs() > 1e-300 { t[(i, j)] / s } else { 0.0 };
        }
    }
    Ok(u * t * v.transpose())
}

/// How the functional maps follow the point maps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CStep {
    /// The exact minimizer of `E` (the Sylvester solution).
    Exact,
    /// The pull-backs of the point maps (`C12 = Phi_Y^T M_Y Phi_X[T21]`,
    /// `C21` likewise), as Ren et al. keep them: `E` is then not
    /// guaranteed to fall.
    PullBack,
}

/// The pull-back `Phi_from^T M_from Phi_to[t]`.
fn pull_back(from: &ShapeBasis<'_>, to: &ShapeBasis<'_>, t: &[u32], k: usize) -> Mat<f64> {
    let b = gather(to.phi, t, k);
    weighted_product(from.phi.subcols(0, k), from.mass, b.as_ref())
}

/// `rounds` rounds of the map steps (both directions) then the `C` steps;
/// the state and `E` at the start and after each round.
pub fn refine(
    x: &ShapeBasis<'_>,
    y: &ShapeBasis<'_>,
    mut s: State,
    w: &Weights,
    rounds: usize,
    c_step_kind: CStep,
) -> Result<(State, Vec<f64>), MatchError> {
    let k = s.c12.nrows();
    // The embeddings of each state serve its energy and the next map step.
    let mut e = both_embeddings(x, y, &s, w);
    let mut energies = vec![energy_of(x, y, &s, &e)];
    for _ in 0..rounds {
        let (t21, t12) = rayon::join(|| map_step(&e.0, x, &s.t21), || map_step(&e.1, y, &s.t12));
        s.t21 = t21;
        s.t12 = t12;
        match c_step_kind {
            CStep::Exact => {
                s.c12 = c_step(y, x, &s.t21, &s.t12, k, w)?;
                s.c21 = c_step(x, y, &s.t12, &s.t21, k, w)?;
            }
            CStep::PullBack => {
                s.c12 = pull_back(y, x, &s.t21, k);
                s.c21 = pull_back(x, y, &s.t12, k);
            }
        }
        e = both_embeddings(x, y, &s, w);
        energies.push(energy_of(x, y, &s, &e));
    }
    Ok((s, energies))
}

/// The coupled refinement of fm's first dense map `t21` and its `C12`,
/// with the weights of `p`: the refined state and its energies.
pub fn from_dense(
    x: &Prepared,
    y: &Prepared,
    t21: Vec<u32>,
    c12: Mat<f64>,
    p: &FmParams,
) -> Result<(State, Vec<f64>), MatchError> {
    let k = c12.nrows();
    let normalized = |values: &[f64]| -> Vec<f64> {
        let top = values[k - 1].max(1e-300);
        values[..k].iter().map(|v| v / top).collect()
    };
    fn side<'a>(s: &'a Prepared, lambda: Vec<f64>) -> ShapeBasis<'a> {
        ShapeBasis {
            phi: s.spectral.phi.as_ref(),
            mass: &s.spectral.mass,
            lambda,
            windows: Windows {
                cell: &s.cell,
                members: &s.members,
                hoods: &s.hoods,
            },
        }
    }
    let xs = side(x, normalized(&x.spectral.values));
    let ys = side(y, normalized(&y.spectral.values));
    // The first map from X to Y: each subsample point of X to the
    // subsample point of Y nearest in ZoomOut's reading with C21 = C12^T.
    let carried_y = y.phi_sample.subcols(0, k) * &c12;
    let sub12 = crate::zoomout::nearest_rows(x.phi_sample.subcols(0, k), carried_y.as_ref());
    let t12: Vec<u32> = (0..x.cell.len())
        .map(|v| y.sample[sub12[x.cell[v] as usize] as usize])
        .collect();
    let state = State {
        c21: c12.transpose().to_owned(),
        c12,
        t21,
        t12,
    };
    let weights = Weights {
        orthogonality: 1.0,
        bijectivity: p.w_bijectivity,
        properness: p.w_properness,
        laplacian: p.w_commutativity,
    };
    let c_step = if p.coupled_pull_back {
        CStep::PullBack
    } else {
        CStep::Exact
    };
    refine(&xs, &ys, state, &weights, p.coupled_rounds, c_step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::Spectral;
    use mesh_core::{Shape, shapes};

    #[test]
    fn the_refinement_never_raises_its_energy() {
        let k = 12;
        let x_mesh = shapes::icosphere(2, 1.0);
        // Y: the sphere stretched along one axis, its vertices renumbered.
        let perm = shapes::permutation(x_mesh.n_vertices(), 7);
        let mut positions = vec![[0.0; 3]; x_mesh.n_vertices()];
        for (v, &p) in perm.iter().enumerate() {
            let q = x_mesh.positions()[v];
            positions[p as usize] = [1.3 * q[0], q[1], 0.8 * q[2]];
        }
        let faces: Vec<[u32; 3]> = x_mesh
            .faces()
            .iter()
            .map(|f| f.map(|v| perm[v as usize]))
            .collect();
        let y_mesh = mesh_core::TriMesh::new(positions, faces).unwrap();
        let (x, y) = (
            Spectral::new(
                &Shape::new("x", x_mesh.clone()),
                k,
                &mesh_core::Cancel::never(),
            )
            .unwrap(),
            Spectral::new(
                &Shape::new("y", y_mesh.clone()),
                k,
                &mesh_core::Cancel::never(),
            )
            .unwrap(),
        );
        // One cell per shape: every search is global.
        let all = |n: usize| (vec![0u32; n], vec![(0..n as u32).collect::<Vec<_>>()]);
        let (cx, mx) = all(x.n());
        let (cy, my) = all(y.n());
        let hoods = vec![vec![0u32]];
        let lambda = |s: &Spectral| -> Vec<f64> {
            s.values[..k].iter().map(|v| v / s.values[k - 1]).collect()
        };
        let xs = ShapeBasis {
            phi: x.phi.as_ref(),
            mass: &x.mass,
            lambda: lambda(&x),
            windows: Windows {
                cell: &cx,
                members: &mx,
                hoods: &hoods,
            },
        };
        let ys = ShapeBasis {
            phi: y.phi.as_ref(),
            mass: &y.mass,
            lambda: lambda(&y),
            windows: Windows {
                cell: &cy,
                members: &my,
                hoods: &hoods,
            },
        };
        // A poor start: maps shifted by a rotation of the indices, C the
        // identity.
        let n = x.n();
        let state = State {
            c12: Mat::identity(k, k),
            c21: Mat::identity(k, k),
            t21: (0..n as u32).map(|v| (v * 7 + 3) % n as u32).collect(),
            t12: (0..n as u32).map(|v| (v * 11 + 5) % n as u32).collect(),
        };
        let w = Weights {
            orthogonality: 1.0,
            bijectivity: 1.0,
            properness: 1.0,
            laplacian: 1.0,
        };
        let (out, energies) = refine(&xs, &ys, state, &w, 6, CStep::Exact).unwrap();
        for e in energies.windows(2) {
            assert!(e[1] <= e[0] * (1.0 + 1e-12), "{energies:?}");
        }
        assert!(energies[6] < 0.5 * energies[0], "{energies:?}");
        // The C step is the exact minimizer: a perturbed C12 is not better.
        let base = energy(&xs, &ys, &out, &w);
        let mut worse = out.clone();
        worse.c12[(1, 2)] += 1e-3;
        assert!(energy(&xs, &ys, &worse, &w) > base);
    }

    #[test]
    fn the_sylvester_solution_satisfies_its_equation() {
        let k = 5;
        let a = Mat::from_fn(k, k, |i, j| ((i * 3 + j * 7) % 5) as f64 - 2.0);
        let p = a.transpose() * &a + Mat::<f64>::identity(k, k);
        let b = Mat::from_fn(k, k, |i, j| ((i * 2 + j) % 3) as f64);
        let q = b.transpose() * &b;
        let r = Mat::from_fn(k, k, |i, j| (i as f64) - 0.5 * (j as f64));
        let x = sylvester(&p, &q, &r).unwrap();
        let lhs = &p * &x + &x * &q;
        for i in 0..k {
            for j in 0..k {
                assert!((lhs[(i, j)] - r[(i, j)]).abs() < 1e-9);
            }
        }
    }
}
