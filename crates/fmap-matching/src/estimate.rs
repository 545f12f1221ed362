//! The functional maps before the dense map: WKS descriptors of both
//! shapes, the fit of `C` at the first size from each sign and order
//! hypothesis of the first eigenfunctions (each a prior on the fit), and
//! the subsample's ZoomOut from each start, the start of lowest spectral
//! energy chosen at each of the `select_paths` comparison sizes.

use crate::prepare::Prepared;
use crate::spectral::{self, Spectral};
use crate::{FmMatcher, fit, zoomout};
use faer::Mat;
use match_kit::alignment::hypotheses;
use mesh_core::{MatchError, Shape};
use rayon::prelude::*;

/// Points of the subsample on which sign hypotheses are scored.
const SIGN_POINTS: usize = 1000;
/// Eigenfunctions (after the constant one) whose signs and order are searched.
const SIGN_DIMS: usize = 10;
/// Neighbouring eigenfunctions may trade places below this eigenvalue ratio.
const SWAP_RATIO: f64 = 1.1;

/// A functional map and the subsample map it came with.
#[derive(Clone, Debug)]
pub struct MapEstimate {
    /// `C` at the subsample's last size (coefficients on X to coefficients
    /// on Y).
    pub c: Mat<f64>,
    /// Each subsample point of Y to a subsample point of X (indices into the
    /// subsamples).
    pub map: Vec<u32>,
}

impl FmMatcher {
    /// The functional maps `C` (at the subsample's last size, coefficients
    /// on X to coefficients on Y) and their subsample maps, before the
    /// dense map: one per start chosen at the `select_paths` comparison
    /// sizes, the one chosen at `select_size` first. Stopped with
    /// [`MatchError::Stopped`] once `cancel` says so.
    pub fn functional_maps(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Vec<MapEstimate>, MatchError> {
        let p = &self.params;
        let x = self.prepared_until(null, cancel)?;
        let y = self.prepared_until(target, cancel)?;
        let (sx, sy) = (&x.spectral, &y.spectral);
        // Descriptors at X's energies.
        // The basis of the smaller of the two shapes.
        let k = p.k_max.min(sx.phi.ncols()).min(sy.phi.ncols());
        // The descriptors' eigenpairs: the first `descriptor_k` (0: all).
        let kd = if p.descriptor_k == 0 {
            k
        } else {
            p.descriptor_k.clamp(p.k_init, k)
        };
        let (e_min, e_max) = (
            sx.values[1].max(1e-12).ln(),
            sx.values[kd - 1].max(1e-12).ln(),
        );
        let sigma = 7.0 * (e_max - e_min) / p.energies as f64;
        let (lo, hi) = (e_min + 2.0 * sigma, e_max - 2.0 * sigma);
        let all: Vec<f64> = (0..p.energies)
            .map(|i| lo + (hi - lo) * i as f64 / (p.energies - 1) as f64)
            .collect();
        let energies: Vec<f64> = all.iter().step_by(p.descriptor_step).copied().collect();
        let e = energies.len();
        let (fx, fy) = rayon::join(
            || sx.wks(&energies, sigma, kd),
            || sy.wks(&energies, sigma, kd),
        );
        let k0 = p.k_init;
        let a = sx.project(&fx, e, k0);
        let b = sy.project(&fy, e, k0);
        // The descriptors' orientation operators on X and on Y, computed once
        // when a term uses them (`w_orient` in every fit, `free_orient` in
        // the free start's), the per-shape parts once for all descriptors.
        let free_oriented = p.free_start && p.free_orient > 0.0;
        let orientation: Option<Vec<(Mat<f64>, Mat<f64>)>> = (p.w_orient > 0.0 || free_oriented)
            .then(|| {
                let (ox, oy) = rayon::join(
                    || spectral::OrientationFrames::new(null, sx, k0),
                    || spectral::OrientationFrames::new(target, sy, k0),
                );
                (0..e)
                    .into_par_iter()
                    .map(|c| (ox.operator(&fx, e, c), oy.operator(&fy, e, c)))
                    .collect()
            });
        let operators: Vec<(Mat<f64>, Mat<f64>, f64)> = (0..e)
            .into_par_iter()
            .flat_map_iter(|c| {
                let mut v = Vec::new();
                if p.w_comm > 0.0 {
                    v.push((
                        sx.multiplication(&fx, e, c, k0),
                        sy.multiplication(&fy, e, c, k0),
                        p.w_comm,
                    ));
                }
                if let Some(oriented) = &orientation
                    && p.w_orient > 0.0
                {
                    let (ox, oy) = &oriented[c];
                    v.push((ox.clone(), oy.clone(), p.w_orient));
                }
                v
            })
            .collect();
        // Sign and order hypotheses of the first eigenfunctions (global point
        // signatures on the first points of the subsample), each a prior on
        // the fit; every hypothesis is refined by ZoomOut and the lowest
        // spectral energy wins.
        let m = SIGN_DIMS.min(k0 - 1);
        let gps = |s: &Spectral, prep: &Prepared, dims: usize| -> Vec<f64> {
            prep.sample
                .iter()
                .take(SIGN_POINTS)
                .flat_map(|&v| {
                    (1..=dims).map(move |j| s.phi[(v as usize, j)] / s.values[j].max(1e-300).sqrt())
                })
                .collect()
        };
        let xs = gps(sx, &x, m);
        let ys = gps(sy, &y, m + 1);
        let swappable: Vec<bool> = (0..m)
            .map(|j| {
                let close = |v: &[f64]| v[j + 2] < SWAP_RATIO * v[j + 1];
                close(&sx.values) || close(&sy.values)
            })
            .collect();
        let hyps = hypotheses(&xs, m, &ys, m + 1, &swappable, p.beam.max(p.hypotheses));
        // Each hypothesis grown to `select_size`, the one of lowest energy
        // there grown on to `K` (the energies at one size compare).
        let (px, py) = (x.phi_sample.as_ref(), y.phi_sample.as_ref());
        let select = p.select_size.clamp(k0, k);
        let mut priors: Vec<Option<(Mat<f64>, usize, f64)>> = hyps
            .iter()
            .take(p.hypotheses)
            .map(|h| {
                let mut ch = Mat::zeros(m + 1, m + 1);
                ch[(0, 0)] = 1.0;
                for (j, &(col, sign)) in h.columns.iter().enumerate() {
                    if col < m {
                        ch[(col + 1, j + 1)] = sign;
                    }
                }
                Some((ch, m + 1, p.w_prior))
            })
            .collect();
        if p.free_start {
            priors.push(None);
        }
        // The free start's fit also commutes with the descriptors'
        // orientation operators: without a prior, nothing else decides its
        // left from its right.
        let free_operators: Vec<(Mat<f64>, Mat<f64>, f64)> = match &orientation {
            Some(oriented) if free_oriented => operators
                .iter()
                .cloned()
                .chain(
                    oriented
                        .iter()
                        .map(|(ox, oy)| (ox.clone(), oy.clone(), p.free_orient)),
                )
                .collect(),
            _ => operators.clone(),
        };
        let starts = priors
            .into_iter()
            .map(|prior| {
                cancel.check()?;
                let operators = if prior.is_some() {
                    &operators
                } else {
                    &free_operators
                };
                let c0 = fit::fit(&fit::Terms {
                    a: &a,
                    b: &b,
                    lx: &sx.values[..k0],
                    ly: &sy.values[..k0],
                    w_lap: p.w_lap,
                    operators,
                    prior,
                })?;
                Ok(zoomout::Iterate::start(px, py, &c0))
            })
            .collect::<Result<Vec<_>, MatchError>>()?;
        let zoom_to = zoomout::handover_size(p, k);
        // At each comparison size, from `select_size` down, the start of
        // lowest energy there (the earlier of equals), grown on to the end
        // along its own sizes. A start chosen at two sizes of the grid
        // grows along the same sizes from both, so it is grown once; from
        // a size off the grid it ends elsewhere, and only equal maps are
        // dropped.
        let paths = p.select_paths.max(1);
        let mut growths = zoomout::Growths::new(starts, px, py, p.step, cancel);
        let mut on_grid_starts = Vec::with_capacity(paths);
        let mut estimates: Vec<MapEstimate> = Vec::with_capacity(paths);
        for i in (0..paths).rev() {
            cancel.check()?;
            let size = if paths == 1 {
                select
            } else {
                k0 + (select - k0) * i / (paths - 1)
            };
            let (start, it) = growths.lowest_energy_at(size)?;
            let it = if growths.on_grid(size) {
                if on_grid_starts.contains(&start) {
                    continue;
                }
                on_grid_starts.push(start);
                // Along the grid as far as the starts were grown.
                growths.grown(start, growths.grid_floor(select).max(size))?
            } else {
                it
            };
            let it = it.grow(px, py, zoom_to, p.step, cancel)?;
            if estimates.iter().all(|e| e.map != it.map) {
                estimates.push(MapEstimate {
                    c: it.c,
                    map: it.map,
                });
            }
        }
        Ok(estimates)
    }
}
