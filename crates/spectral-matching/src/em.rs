//! Unsupervised point registration by EM (Mateus et al. 2008, section 5;
//! Horaud et al. 2010): the points of X's embedding are observations, the
//! points of Y's aligned embedding the centres of isotropic Gaussian clusters,
//! plus one uniform cluster for outliers. The E-step gives each observation's
//! responsibilities; the M-step the orthogonal transform `R` (rotation or
//! reflection, by Procrustes on the weighted cross-covariance) and the common
//! variance `sigma^2`.
//!
//! Bounded memory: each observation keeps its responsibilities towards its
//! `neighbors` nearest centres only (a kd-tree query), so the work per
//! iteration is `O(N neighbors log M)` and no `N x M` matrix exists.

use faer::Mat;
use mesh_core::knn::NearestNeighbors;
use mesh_core::{Cancel, MatchError};

/// The result of a registration.
#[derive(Clone, Debug, PartialEq)]
pub struct Registration {
    /// `k x k` orthogonal transform, row-major: centre `y` maps to `R y`.
    pub r: Vec<f64>,
    /// Final variance.
    pub sigma2: f64,
    /// Iterations run.
    pub iterations: usize,
    /// Final mean log-likelihood per observation (higher is better).
    pub log_likelihood: f64,
}

/// `R y` for row-major `k x k` `R` and points `y` (`m x k`).
pub fn transform(r: &[f64], k: usize, y: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; y.len()];
    for (p, o) in y.chunks_exact(k).zip(out.chunks_exact_mut(k)) {
        for a in 0..k {
            o[a] = (0..k).map(|b| r[a * k + b] * p[b]).sum();
        }
    }
    out
}

/// The orthogonal `R` (row-major) minimizing `sum_j |x_map[j] - R y_j|^2`: the
/// Procrustes solution `U V^T` of `B = sum_j x_map[j] y_j^T = U S V^T`.
pub fn procrustes(x: &[f64], y: &[f64], k: usize, map: &[u32]) -> Vec<f64> {
    let mut b = vec![0.0; k * k];
    for (j, &i) in map.iter().enumerate() {
        let (xi, yj) = (&x[i as usize * k..i as usize * k + k], &y[j * k..j * k + k]);
        for a in 0..k {
            for c in 0..k {
                b[a * k + c] += xi[a] * yj[c];
            }
        }
    }
    orthogonal_part(&b, k)
}

/// `U V^T` for `B = U S V^T` (row-major `k x k`); the identity if the SVD fails.
fn orthogonal_part(b: &[f64], k: usize) -> Vec<f64> {
    let bm = Mat::<f64>::from_fn(k, k, |i, j| b[i * k + j]);
    let mut r = identity(k);
    if let Ok(svd) = bm.svd() {
        let (u, v) = (svd.U(), svd.V());
        for i in 0..k {
            for j in 0..k {
                r[i * k + j] = (0..k).map(|l| u[(i, l)] * v[(j, l)]).sum();
            }
        }
    }
    r
}

/// `R y` for every centre.
pub fn apply(reg: &Registration, k: usize, y: &[f64]) -> Vec<f64> {
    transform(&reg.r, k, y)
}

/// The `k x k` identity, row-major.
pub fn identity(k: usize) -> Vec<f64> {
    (0..k * k)
        .map(|i| if i / k == i % k { 1.0 } else { 0.0 })
        .collect()
}

/// The EM's settings: how many nearest centres each observation weighs,
/// the outlier cluster's weight, the most iterations.
#[derive(Clone, Copy, Debug)]
pub struct Em {
    /// Nearest centres per observation.
    pub neighbors: usize,
    /// The uniform outlier cluster's weight `w`.
    pub outliers: f64,
    /// The most iterations.
    pub iterations: usize,
}

impl Em {
    /// Register centres `y` (`m x k`) to observations `x` (`n x k`),
    /// starting from the identity.
    pub fn register(
        &self,
        x: &[f64],
        y: &[f64],
        k: usize,
        cancel: &Cancel,
    ) -> Result<Registration, MatchError> {
        self.register_from(x, y, k, identity(k), cancel)
    }

    /// [`Em::register`] starting from the orthogonal transform `start`
    /// (row-major `k x k`); stopped with [`MatchError::Stopped`] once
    /// `cancel` says so.
    pub fn register_from(
        &self,
        x: &[f64],
        y: &[f64],
        k: usize,
        start: Vec<f64>,
        cancel: &Cancel,
    ) -> Result<Registration, MatchError> {
        let (neighbors, outliers, iterations) = (self.neighbors, self.outliers, self.iterations);
        let n = x.len() / k;
        let m = y.len() / k;
        let mut r = start;
        let nn = neighbors.min(m).max(1);
        // sigma^2 starts at the mean squared distance over all (observation,
        // centre) pairs, as in coherent point drift: broad, so that the first
        // iterations see the clouds' overall shape, then shrinking.
        let mut sigma2 = {
            let (mut sx, mut sy) = (vec![0.0; k], vec![0.0; k]);
            let (mut qx, mut qy) = (0.0, 0.0);
            for p in x.chunks_exact(k) {
                for a in 0..k {
                    sx[a] += p[a];
                    qx += p[a] * p[a];
                }
            }
            for p in y.chunks_exact(k) {
                for a in 0..k {
                    sy[a] += p[a];
                    qy += p[a] * p[a];
                }
            }
            let cross: f64 = (0..k).map(|a| sx[a] * sy[a]).sum();
            let total = m as f64 * qx + n as f64 * qy - 2.0 * cross;
            (total / (n as f64 * m as f64 * k as f64)).max(1e-6)
        };
        let mut ll = f64::NEG_INFINITY;
        let mut done = 0;
        for it in 0..iterations {
            cancel.check()?;
            done = it + 1;
            let centres = transform(&r, k, y);
            let tree = NearestNeighbors::new(&centres, k);
            // The uniform outlier cluster, as in coherent point drift (Myronenko &
            // Song 2010): a centre's posterior is e_j / (sum e_j' + c) with
            // e_j = exp(-d_j^2 / 2 sigma^2) and c = w / (1 - w) * M / N *
            // (2 pi sigma^2)^(k/2).
            let c = outliers / (1.0 - outliers) * m as f64 / n as f64
                * (2.0 * std::f64::consts::PI * sigma2).powf(k as f64 / 2.0);
            let mut b = vec![0.0; k * k];
            let mut wsum = 0.0;
            let mut dsum = 0.0;
            let mut llsum = 0.0;
            for p in x.chunks_exact(k) {
                let near = tree.knn(p, nn);
                let dmin = near.first().map_or(0.0, |&(_, d2)| d2);
                // Responsibilities, shifted by the nearest distance for stability.
                let w: Vec<f64> = near
                    .iter()
                    .map(|&(_, d2)| (-(d2 - dmin) / (2.0 * sigma2)).exp())
                    .collect();
                let z: f64 = w.iter().sum::<f64>() + (c * (dmin / (2.0 * sigma2)).exp()).min(1e300);
                llsum += z.ln() - dmin / (2.0 * sigma2);
                for (&(j, d2), wj) in near.iter().zip(&w) {
                    let pj = wj / z;
                    if pj < 1e-12 {
                        continue;
                    }
                    let yj = &y[j as usize * k..j as usize * k + k];
                    for a in 0..k {
                        for bb in 0..k {
                            b[a * k + bb] += pj * p[a] * yj[bb];
                        }
                    }
                    wsum += pj;
                    dsum += pj * d2;
                }
            }
            let new_ll = llsum / n as f64 - 0.5 * k as f64 * sigma2.ln();
            // Procrustes: R = U V^T for B = U S V^T.
            r = orthogonal_part(&b, k);
            let new_sigma2 = (dsum / (k as f64 * wsum.max(1e-300))).max(1e-10);
            let converged = (new_ll - ll).abs() < 1e-7 * new_ll.abs().max(1.0)
                && (new_sigma2 - sigma2).abs() < 1e-6 * sigma2;
            sigma2 = new_sigma2;
            ll = new_ll;
            if converged {
                break;
            }
        }
        Ok(Registration {
            r,
            sigma2,
            iterations: done,
            log_likelihood: ll,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotated_cloud_in_another_order_is_registered() {
        // A 3-D cloud and a copy, in another order, under a rotation about z
        // by 0.3 rad; the registration undoes it.
        let k = 3;
        let mut x = Vec::new();
        for i in 0..400 {
            let t = i as f64 * 0.1;
            x.extend([t.sin() * (1.0 + 0.1 * t), (0.7 * t).cos(), 0.05 * t - 1.0]);
        }
        let (s, c) = 0.3f64.sin_cos();
        let q = [c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0];
        let mut y = transform(&q, k, &x);
        // Reverse the order of the centres.
        let rows: Vec<Vec<f64>> = y.chunks_exact(k).rev().map(|r| r.to_vec()).collect();
        y = rows.concat();
        let em = Em {
            neighbors: 8,
            outliers: 0.05,
            iterations: 100,
        };
        let reg = em.register(&x, &y, k, &Cancel::never()).unwrap();
        let back: Vec<f64> = apply(&reg, k, &y)
            .chunks_exact(k)
            .rev()
            .flat_map(|r| r.to_vec())
            .collect();
        let err = back
            .iter()
            .zip(&x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-6, "{err}");
    }
}
