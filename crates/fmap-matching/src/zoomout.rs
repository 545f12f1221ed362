//! ZoomOut (Melzi et al. 2019) on farthest-point subsamples, and nearest
//! neighbours in spectral embeddings.
//!
//! With `Phi_X, Phi_Y` the eigenfunctions at the subsample points, a map `T`
//! from Y to X and a functional map `C` (coefficients on X to coefficients on
//! Y: `Phi_X[T] ~ Phi_Y C`), the spectral energy at size `k` is
//!
//! `E_k(C, T) = sum_y |Phi_Y(y)[..k] - Phi_X(T(y))[..k] C^T|^2`,
//!
//! X's embedding carried over by `C^T` and Y's left alone, as in Melzi et al.
//! (and pyFM). One ZoomOut step at size `k` minimizes it over `T` (each point's
//! nearest neighbour, [`nearest_rows`]) and then over `C` (least squares,
//! `C^T = Phi_X[T]^+ Phi_Y`): neither can raise it. The size then grows by
//! `step` up to the basis size, each step starting from the previous map.
//!
//! The other reading, `|Phi_Y C - Phi_X[T]|^2`, is minimized by the same
//! alternation but shrinks: its least-squares `C` regresses towards zero on a
//! noisy map, `Phi_Y C` then lies closer to the points of X with little
//! high-frequency content, and the map drifts. On SHREC'10 dog isometry 1 it
//! left a median error of 7.0 units (7.5 mean edges), 18% of the vertices
//! nearer their mirror image.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};
use mesh_core::MatchError;
use rayon::prelude::*;

/// For each row of `q`, the index of the nearest row of `db` (Euclidean),
/// by blocks of `||q||^2 + ||d||^2 - 2 q d^T`.
pub fn nearest_rows(q: MatRef<'_, f64>, db: MatRef<'_, f64>) -> Vec<u32> {
    let nd = db.nrows();
    let dn: Vec<f64> = (0..nd)
        .map(|r| (0..db.ncols()).map(|c| db[(r, c)] * db[(r, c)]).sum())
        .collect();
    const BLOCK: usize = 256;
    let starts: Vec<usize> = (0..q.nrows()).step_by(BLOCK).collect();
    starts
        .par_iter()
        .flat_map_iter(|&s| {
            let e = (s + BLOCK).min(q.nrows());
            let qb = q.subrows(s, e - s);
            let g = qb * db.transpose();
            (0..e - s)
                .map(|r| {
                    let mut best = (f64::INFINITY, 0u32);
                    for c in 0..nd {
                        let d = dn[c] - 2.0 * g[(r, c)];
                        if d < best.0 {
                            best = (d, c as u32);
                        }
                    }
                    best.1
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// `Phi_X[..k] C^T`: X's embedding carried into Y's basis.
fn carried(px: MatRef<'_, f64>, c: &Mat<f64>) -> Mat<f64> {
    let k = c.nrows();
    px.subcols(0, k) * c.transpose()
}

/// The spectral energy `E_k(C, T)`.
pub fn energy(px: MatRef<'_, f64>, py: MatRef<'_, f64>, c: &Mat<f64>, map: &[u32]) -> f64 {
    let k = c.nrows();
    (0..py.nrows())
        .map(|r| {
            let x = px.row(map[r] as usize).subcols(0, k) * c.transpose();
            (0..k)
                .map(|j| {
                    let d = py[(r, j)] - x[j];
                    d * d
                })
                .sum::<f64>()
        })
        .sum()
}

/// The map from `C`: each point of Y to the point of X whose carried
/// embedding is nearest.
pub fn map_from(px: MatRef<'_, f64>, py: MatRef<'_, f64>, c: &Mat<f64>) -> Vec<u32> {
    let k = c.nrows();
    let db = carried(px, c);
    nearest_rows(py.subcols(0, k), db.as_ref())
}

/// `C` at size `k` from a map: `C^T` the least-squares solution of
/// `Phi_X[T][..k] C^T = Phi_Y[..k]`.
pub fn c_from(
    px: MatRef<'_, f64>,
    py: MatRef<'_, f64>,
    map: &[u32],
    k: usize,
) -> Result<Mat<f64>, MatchError> {
    let y = py.subcols(0, k);
    let xt = Mat::from_fn(map.len(), k, |r, j| px[(map[r] as usize, j)]);
    let mut gram = xt.transpose() * &xt;
    let trace: f64 = (0..k).map(|i| gram[(i, i)]).sum::<f64>() / k as f64;
    for i in 0..k {
        gram[(i, i)] += 1e-10 * trace.max(1e-300);
    }
    let mut rhs = xt.transpose() * y;
    let llt = gram
        .llt(Side::Lower)
        .map_err(|e| MatchError::SolverFailed {
            what: "the subsample's least squares for the functional map",
            detail: format!("{e:?}"),
        })?;
    llt.solve_in_place(&mut rhs);
    Ok(rhs.transpose().to_owned())
}

/// A ZoomOut iterate: `C` at its current size and the map it gives.
#[derive(Clone, Debug)]
pub struct Iterate {
    /// The functional map (`k x k`).
    pub c: Mat<f64>,
    /// Each point of Y to a point of X, from `c` ([`map_from`]).
    pub map: Vec<u32>,
}

impl Iterate {
    /// The start from `c0`: its map.
    pub fn start(px: MatRef<'_, f64>, py: MatRef<'_, f64>, c0: &Mat<f64>) -> Self {
        Self {
            c: c0.clone(),
            map: map_from(px, py, c0),
        }
    }

    /// Grow by `step` up to size `k_to`: at each size, `C` from the map,
    /// then the map from `C`.
    pub fn grow(
        mut self,
        px: MatRef<'_, f64>,
        py: MatRef<'_, f64>,
        k_to: usize,
        step: usize,
    ) -> Result<Self, MatchError> {
        let mut k = self.c.nrows();
        while k < k_to {
            k = (k + step).min(k_to);
            self.c = c_from(px, py, &self.map, k)?;
            self.map = map_from(px, py, &self.c);
        }
        Ok(self)
    }

    /// Its spectral energy `E_k(C, T)`.
    pub fn energy(&self, px: MatRef<'_, f64>, py: MatRef<'_, f64>) -> f64 {
        energy(px, py, &self.c, &self.map)
    }
}

/// Of `starts`, the one of lowest spectral energy once grown to `size` (the
/// earlier of equals), grown.
pub fn lowest_energy_at(
    starts: &[Iterate],
    px: MatRef<'_, f64>,
    py: MatRef<'_, f64>,
    size: usize,
    step: usize,
) -> Result<Iterate, MatchError> {
    let mut best: Option<(f64, Iterate)> = None;
    for start in starts {
        let it = start.clone().grow(px, py, size, step)?;
        let e = it.energy(px, py);
        if best.as_ref().is_none_or(|b| e < b.0) {
            best = Some((e, it));
        }
    }
    best.map(|(_, it)| it).ok_or(MatchError::NoCandidate {
        what: "sign hypothesis",
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rows_agree_with_brute_force() {
        let db = Mat::from_fn(300, 5, |i, j| {
            ((i * 13 + j * 7) % 17) as f64 * 0.3 - (j as f64)
        });
        let q = Mat::from_fn(40, 5, |i, j| {
            ((i * 5 + j * 11) % 19) as f64 * 0.25 - (j as f64)
        });
        let got = nearest_rows(q.as_ref(), db.as_ref());
        for r in 0..40 {
            let d = |c: usize| {
                (0..5)
                    .map(|j| (q[(r, j)] - db[(c, j)]).powi(2))
                    .sum::<f64>()
            };
            let best = (0..300).map(d).fold(f64::INFINITY, f64::min);
            assert!((d(got[r] as usize) - best).abs() < 1e-9);
        }
    }

    #[test]
    fn zoomout_steps_never_raise_the_spectral_energy() {
        // Two "embeddings": X and a noisy, sign-flipped, permuted copy.
        let (n, k) = (400, 12);
        let px = Mat::from_fn(n, k, |i, j| {
            ((i as f64 + 1.0) * (j as f64 + 1.0) * 0.37).sin()
        });
        let perm: Vec<usize> = (0..n).map(|i| (i * 7 + 3) % n).collect();
        let py = Mat::from_fn(n, k, |i, j| {
            let s = if j % 3 == 1 { -1.0 } else { 1.0 };
            s * px[(perm[i], j)] + 0.01 * ((i * j) as f64).cos()
        });
        // A poor start: the identity map.
        let mut map: Vec<u32> = (0..n as u32).collect();
        let mut last = f64::INFINITY;
        for kk in [4, 8, 12] {
            for _ in 0..4 {
                let c = c_from(px.as_ref(), py.as_ref(), &map, kk).unwrap();
                let e1 = energy(px.as_ref(), py.as_ref(), &c, &map);
                assert!(e1 <= last + 1e-9, "C step raised E_{kk}: {e1} > {last}");
                map = map_from(px.as_ref(), py.as_ref(), &c);
                let e2 = energy(px.as_ref(), py.as_ref(), &c, &map);
                assert!(e2 <= e1 + 1e-9, "map step raised E_{kk}: {e2} > {e1}");
                last = e2;
            }
            last = f64::INFINITY; // the energy changes with k
        }
    }
}
