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

use crate::FmParams;
use crate::dense::SearchScalar;
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};
use mesh_core::{Cancel, MatchError};
use rayon::prelude::*;

/// For each row of `q`, the index of the nearest row of `db` (Euclidean),
/// by blocks of `||q||^2 + ||d||^2 - 2 q d^T` (in `f64`, or `f32` where the
/// order of the distances is what matters).
pub fn nearest_rows<T: SearchScalar>(q: MatRef<'_, T>, db: MatRef<'_, T>) -> Vec<u32> {
    let nd = db.nrows();
    let dn: Vec<T> = (0..nd)
        .map(|r| {
            (0..db.ncols()).fold(T::ZERO, |sum, c| {
                let v = db[(r, c)];
                sum + v * v
            })
        })
        .collect();
    let starts: Vec<usize> = (0..q.nrows()).step_by(BLOCK).collect();
    starts
        .par_iter()
        .flat_map_iter(|&s| {
            let e = (s + BLOCK).min(q.nrows());
            // `d q^T`, so that each point of Y reads its column in order.
            let g = db * q.subrows(s, e - s).transpose();
            (0..e - s)
                .map(|r| {
                    let mut best = (T::INFINITY, 0u32);
                    for (c, &gc) in column(g.as_ref(), r).iter().enumerate() {
                        let d = dn[c] - T::TWO * gc;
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

/// Points of Y per task of the searches.
const BLOCK: usize = 256;

/// Column `j` of a column-major matrix, as a slice.
fn column<T: SearchScalar>(m: MatRef<'_, T>, j: usize) -> &[T] {
    m.col(j)
        .try_as_col_major()
        .expect("a product is column-major")
        .as_slice()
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
/// embedding is nearest ([`nearest_rows_checked`]).
pub fn map_from(px: MatRef<'_, f64>, py: MatRef<'_, f64>, c: &Mat<f64>) -> Vec<u32> {
    let k = c.nrows();
    let db = carried(px, c);
    nearest_rows_checked(py.subcols(0, k), db.as_ref())
}

/// [`nearest_rows`] in `f64`, searched in `f32`: for each row the rows of
/// `db` whose `f32` distance is within the `f32` products' error of the
/// least are compared again in `f64`, so the result is the `f64` search's
/// (up to ties within `f64` rounding) at about the cost of the `f32` one.
pub fn nearest_rows_checked(q: MatRef<'_, f64>, db: MatRef<'_, f64>) -> Vec<u32> {
    let (nd, k) = (db.nrows(), db.ncols());
    let q32 = Mat::from_fn(q.nrows(), k, |r, j| q[(r, j)] as f32);
    let db32 = Mat::from_fn(nd, k, |r, j| db[(r, j)] as f32);
    // The rows as columns, for the f64 checks, which read one row at a time.
    let db_rows = db.transpose().to_owned();
    let norm = |row: &[f64]| row.iter().map(|v| v * v).sum::<f64>();
    let dn: Vec<f64> = (0..nd).map(|c| norm(column(db_rows.as_ref(), c))).collect();
    let dn32: Vec<f32> = dn.iter().map(|&d| d as f32).collect();
    // A bound on the error of `|d|^2 - 2 q d^T` in f32 for one candidate
    // `d`: `unit (|q|^2 + |d|^2)` (k products summed, each below
    // `(|q|^2 + |d|^2) / 2`), doubled for safety. A candidate is checked
    // in f64 if its f32 distance, less its bound, is below the least f32
    // distance plus that one's bound.
    let unit = 2.0 * (k as f64 + 2.0) * f64::from(f32::EPSILON);
    let bound: Vec<f64> = dn.iter().map(|&n| unit * n).collect();
    let starts: Vec<usize> = (0..q.nrows()).step_by(BLOCK).collect();
    starts
        .par_iter()
        .flat_map_iter(|&s| {
            let e = (s + BLOCK).min(q.nrows());
            let g = db32.as_ref() * q32.subrows(s, e - s).transpose();
            let mut d32 = vec![0.0f32; nd];
            let mut q_row = vec![0.0; k];
            (0..e - s)
                .map(|r| {
                    for (j, v) in q_row.iter_mut().enumerate() {
                        *v = q[(s + r, j)];
                    }
                    let (mut least, mut at) = (f32::INFINITY, 0);
                    let products = d32.iter_mut().zip(column(g.as_ref(), r)).zip(&dn32);
                    for (c, ((d, &gc), &n)) in products.enumerate() {
                        *d = n - 2.0 * gc;
                        if *d < least {
                            (least, at) = (*d, c);
                        }
                    }
                    let threshold = f64::from(least) + bound[at] + 2.0 * unit * norm(&q_row);
                    let mut best = (f64::INFINITY, 0u32);
                    for (c, &d) in d32.iter().enumerate() {
                        if f64::from(d) - bound[c] <= threshold {
                            let candidate = column(db_rows.as_ref(), c);
                            let dot: f64 = q_row.iter().zip(candidate).map(|(a, b)| a * b).sum();
                            let d = dn[c] - 2.0 * dot;
                            if d < best.0 {
                                best = (d, c as u32);
                            }
                        }
                    }
                    best.1
                })
                .collect::<Vec<_>>()
        })
        .collect()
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

/// The size at which the subsamples' ZoomOut hands over to the whole
/// meshes' dense rounds, for a pair working with `k` eigenfunctions:
/// `p.subsample_k_max` (all `k` for 0), never below the size the starts
/// are compared at (`select_size`).
pub fn handover_size(p: &FmParams, k: usize) -> usize {
    let select = p.select_size.clamp(p.k_init, k);
    if p.subsample_k_max == 0 {
        k
    } else {
        p.subsample_k_max.clamp(select, k)
    }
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
    /// then the map from `C`. Stopped with [`MatchError::Stopped`] once
    /// `cancel` says so.
    pub fn grow(
        mut self,
        px: MatRef<'_, f64>,
        py: MatRef<'_, f64>,
        k_to: usize,
        step: usize,
        cancel: &Cancel,
    ) -> Result<Self, MatchError> {
        let mut k = self.c.nrows();
        while k < k_to {
            cancel.check()?;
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

/// Several starts grown along the sizes `k0, k0 + step, ...` (the grid
/// [`Iterate::grow`] walks from `k0`), every iterate on the grid kept, so
/// that a start grown to several sizes is grown once along the sizes their
/// paths share.
pub struct Growths<'a> {
    px: MatRef<'a, f64>,
    py: MatRef<'a, f64>,
    step: usize,
    /// Each start's iterates at `k0, k0 + step, ...`, as far as grown.
    grid: Vec<Vec<Iterate>>,
    /// Checked at each size grown.
    cancel: Cancel,
}

impl<'a> Growths<'a> {
    /// The starts, all of one size `k0`, grown until `cancel` says to stop
    /// (then [`MatchError::Stopped`]).
    pub fn new(
        starts: Vec<Iterate>,
        px: MatRef<'a, f64>,
        py: MatRef<'a, f64>,
        step: usize,
        cancel: &Cancel,
    ) -> Self {
        Self {
            px,
            py,
            step: step.max(1),
            grid: starts.into_iter().map(|s| vec![s]).collect(),
            cancel: cancel.clone(),
        }
    }

    /// Whether `size` lies on the grid.
    pub fn on_grid(&self, size: usize) -> bool {
        self.grid.first().is_some_and(|g| {
            let k0 = g[0].c.nrows();
            size >= k0 && (size - k0).is_multiple_of(self.step)
        })
    }

    /// The largest size of the grid at or below `size` (at least `k0`).
    pub fn grid_floor(&self, size: usize) -> usize {
        self.grid.first().map_or(size, |g| {
            let k0 = g[0].c.nrows();
            k0 + (size.max(k0) - k0) / self.step * self.step
        })
    }

    /// Start `i` grown to `size` (at least its own), as
    /// `Iterate::grow(size)` from the start gives it.
    pub fn grown(&mut self, i: usize, size: usize) -> Result<Iterate, MatchError> {
        let (px, py, step, cancel) = (self.px, self.py, self.step, &self.cancel);
        let grid = &mut self.grid[i];
        let k0 = grid[0].c.nrows();
        // The last grid size at or below `size`: the path passes it.
        let last = (size.max(k0) - k0) / step;
        while grid.len() <= last {
            let next = grid[grid.len() - 1].clone();
            let k = next.c.nrows() + step;
            grid.push(next.grow(px, py, k, step, cancel)?);
        }
        grid[last].clone().grow(px, py, size, step, cancel)
    }

    /// Of the starts, the one of lowest spectral energy once grown to
    /// `size` (the earlier of equals): its index and the grown iterate.
    pub fn lowest_energy_at(&mut self, size: usize) -> Result<(usize, Iterate), MatchError> {
        let mut best: Option<(f64, usize, Iterate)> = None;
        for i in 0..self.grid.len() {
            let it = self.grown(i, size)?;
            let e = it.energy(self.px, self.py);
            if best.as_ref().is_none_or(|b| e < b.0) {
                best = Some((e, i, it));
            }
        }
        best.map(|(_, i, it)| (i, it))
            .ok_or(MatchError::NoCandidate {
                what: "sign hypothesis",
            })
    }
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
    fn growths_shared_along_the_grid_are_the_growths_from_the_start() {
        let (n, k) = (300, 24);
        let px = Mat::from_fn(n, k, |i, j| {
            ((i as f64 + 1.0) * (j as f64 + 1.0) * 0.37).sin()
        });
        let py = Mat::from_fn(n, k, |i, j| {
            px[((i * 7 + 3) % n, j)] + 0.05 * ((i * j) as f64).cos()
        });
        let starts: Vec<Iterate> = (0..2)
            .map(|s| {
                let c0 = Mat::from_fn(6, 6, |i, j| {
                    if i == j {
                        1.0 - 2.0 * ((i + s) % 2) as f64
                    } else {
                        0.0
                    }
                });
                Iterate::start(px.as_ref(), py.as_ref(), &c0)
            })
            .collect();
        let mut growths = Growths::new(
            starts.clone(),
            px.as_ref(),
            py.as_ref(),
            4,
            &Cancel::never(),
        );
        // On the grid (6, 10, ...) and off it, in an order that reuses it.
        for (i, size) in [(0, 18), (0, 12), (1, 16), (0, 24), (1, 6), (1, 21)] {
            let shared = growths.grown(i, size).unwrap();
            let alone = starts[i]
                .clone()
                .grow(px.as_ref(), py.as_ref(), size, 4, &Cancel::never())
                .unwrap();
            assert_eq!(shared.map, alone.map, "start {i} at {size}");
            assert_eq!(shared.c, alone.c, "start {i} at {size}");
        }
        assert!(growths.on_grid(18) && !growths.on_grid(12) && !growths.on_grid(4));
    }

    #[test]
    fn the_checked_search_agrees_with_the_f64_one() {
        // Rows in close clusters, so that f32 alone would confuse some,
        // and every 50th far out (a norm 1e4 times the others': each
        // candidate's f32 error is bounded by its own norm).
        let db = Mat::from_fn(500, 40, |i, j| {
            let scale = if i % 50 == 7 { 1e4 } else { 1.0 };
            scale * ((i / 5 * 13 + j * 7) % 17) as f64 + 1e-3 * ((i * 31 + j) % 11) as f64
        });
        let q = Mat::from_fn(300, 40, |i, j| db[(i, j)] + 1e-4 * ((i + j) % 3) as f64);
        let exact = nearest_rows(q.as_ref(), db.as_ref());
        assert_eq!(nearest_rows_checked(q.as_ref(), db.as_ref()), exact);
        let q32 = Mat::from_fn(300, 40, |i, j| q[(i, j)] as f32);
        let db32 = Mat::from_fn(500, 40, |i, j| db[(i, j)] as f32);
        let rough = nearest_rows(q32.as_ref(), db32.as_ref());
        assert_ne!(rough, exact, "the test's rows do not need the check");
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
