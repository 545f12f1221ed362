//! Eigenvector alignment (Mateus et al. 2008, section 4): eigenvectors of two
//! shapes correspond up to order and sign. Each eigenvector gets a signature,
//! the density of its values (a Gaussian kernel estimate on a fixed grid, which
//! does not depend on vertex order); the cost of pairing eigenvector `i` of X
//! with `j` of Y is the L2 distance between the density of `u_i` and the better
//! of those of `v_j` and `-v_j`; the Hungarian algorithm picks the pairing.

use pathfinding::kuhn_munkres::kuhn_munkres_min;
use pathfinding::matrix::Matrix;

/// Half-width of the density grid, in standard deviations (the embedding's
/// columns have unit mean square).
const GRID_HALF_WIDTH: f64 = 4.0;

/// The value density of `values` (unit mean square) on `bins` grid points over
/// `[-4, 4]`, by a Gaussian kernel with Silverman's bandwidth.
pub fn density(values: impl Iterator<Item = f64> + Clone, bins: usize) -> Vec<f64> {
    let n = values.clone().count().max(1) as f64;
    let mean = values.clone().sum::<f64>() / n;
    let var = values.clone().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let bw = (1.06 * var.sqrt() * n.powf(-0.2)).max(1e-3);
    let step = 2.0 * GRID_HALF_WIDTH / (bins - 1) as f64;
    let mut p = vec![0.0; bins];
    let norm = 1.0 / (n * bw * (2.0 * std::f64::consts::PI).sqrt());
    for v in values {
        // Only grid points within 4 bandwidths matter.
        let lo = (((v - 4.0 * bw) + GRID_HALF_WIDTH) / step).floor().max(0.0) as usize;
        let hi = ((((v + 4.0 * bw) + GRID_HALF_WIDTH) / step).ceil() as usize).min(bins - 1);
        for (b, pb) in p.iter_mut().enumerate().take(hi + 1).skip(lo) {
            let x = -GRID_HALF_WIDTH + b as f64 * step;
            let z = (x - v) / bw;
            *pb += norm * (-0.5 * z * z).exp();
        }
    }
    p
}

fn l2(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The alignment: column `j` of Y goes to column `perm[j]` of X, multiplied by
/// `sign[j]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    /// `perm[j]`: the eigenvector of X paired with eigenvector `j` of Y.
    pub perm: Vec<usize>,
    /// `sign[j]`: +1 or -1.
    pub sign: Vec<f64>,
    /// `ambiguous[j]`: the two signs cost within 10% of each other (a
    /// symmetric density), left for the registration to decide.
    pub ambiguous: Vec<bool>,
    /// Total cost of the pairing.
    pub cost: f64,
}

/// Align the `k` columns of `y` (an `m x k` row-major embedding) to those of
/// `x` (`n x k`).
pub fn align(x: &[f64], y: &[f64], k: usize, bins: usize) -> Alignment {
    // Each column is read at unit mean square, whatever the embedding's
    // scaling, so that the densities share one grid.
    fn col(e: &[f64], k: usize, c: usize, s: f64) -> impl Iterator<Item = f64> + Clone + '_ {
        let n = (e.len() / k).max(1) as f64;
        let rms = (e.chunks_exact(k).map(|r| r[c] * r[c]).sum::<f64>() / n).sqrt();
        let s = s / rms.max(1e-300);
        e.chunks_exact(k).map(move |r| s * r[c])
    }
    let dx: Vec<Vec<f64>> = (0..k).map(|i| density(col(x, k, i, 1.0), bins)).collect();
    let dy_pos: Vec<Vec<f64>> = (0..k).map(|j| density(col(y, k, j, 1.0), bins)).collect();
    let dy_neg: Vec<Vec<f64>> = (0..k).map(|j| density(col(y, k, j, -1.0), bins)).collect();
    // cost[j][i]: Y's column j against X's column i.
    let mut cost = vec![0.0; k * k];
    let mut best_sign = vec![1.0; k * k];
    let mut amb = vec![false; k * k];
    for j in 0..k {
        for i in 0..k {
            let (p, n) = (l2(&dx[i], &dy_pos[j]), l2(&dx[i], &dy_neg[j]));
            cost[j * k + i] = p.min(n);
            best_sign[j * k + i] = if n < p { -1.0 } else { 1.0 };
            amb[j * k + i] = (p - n).abs() <= 0.1 * p.max(n);
        }
    }
    // The Hungarian algorithm on integer costs (1e-9 resolution).
    let scaled: Vec<i64> = cost.iter().map(|c| (c * 1e9).round() as i64).collect();
    let (perm, total) = match Matrix::from_vec(k, k, scaled) {
        Ok(m) => {
            let (_, assignment) = kuhn_munkres_min(&m);
            let total = (0..k).map(|j| cost[j * k + assignment[j]]).sum();
            (assignment, total)
        }
        Err(_) => ((0..k).collect(), f64::INFINITY),
    };
    let sign = (0..k).map(|j| best_sign[j * k + perm[j]]).collect();
    let ambiguous = (0..k).map(|j| amb[j * k + perm[j]]).collect();
    Alignment {
        perm,
        sign,
        ambiguous,
        cost: total,
    }
}

/// Apply an alignment to Y's embedding: a new `m x k` embedding whose column
/// `perm[j]` is `sign[j]` times Y's column `j`.
pub fn apply(y: &[f64], k: usize, a: &Alignment) -> Vec<f64> {
    let mut out = vec![0.0; y.len()];
    for (r, o) in y.chunks_exact(k).zip(out.chunks_exact_mut(k)) {
        for j in 0..k {
            o[a.perm[j]] = a.sign[j] * r[j];
        }
    }
    out
}

/// The inverse of [`apply`]: X's embedding moved into Y's columns.
pub fn apply_inverse(x: &[f64], k: usize, a: &Alignment) -> Vec<f64> {
    let mut out = vec![0.0; x.len()];
    for (r, o) in x.chunks_exact(k).zip(out.chunks_exact_mut(k)) {
        for j in 0..k {
            o[j] = a.sign[j] * r[a.perm[j]];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_density_integrates_to_one() {
        let v: Vec<f64> = (0..1000).map(|i| ((i as f64) * 0.7).sin() * 1.2).collect();
        let p = density(v.iter().copied(), 128);
        let step = 8.0 / 127.0;
        let total: f64 = p.iter().sum::<f64>() * step;
        assert!((total - 1.0).abs() < 0.01, "{total}");
    }

    #[test]
    fn permutation_and_signs_are_recovered() {
        // Three columns with distinct, asymmetric value distributions.
        let n = 3000;
        let k = 3;
        let mut x = Vec::with_capacity(n * k);
        for i in 0..n {
            let t = i as f64 / n as f64;
            x.push(2.0 * t * t - 0.7); // skewed right
            x.push((8.0 * t).sin() + 0.3 * t); // bimodal-ish
            x.push(-(3.0 * t).exp() / 8.0 + 1.0); // skewed left
        }
        // Y: columns (2, 0, 1) of X, signs (-, +, -), rows in another order.
        let mut y = Vec::with_capacity(n * k);
        for i in (0..n).rev() {
            let r = &x[i * k..i * k + k];
            y.extend([-r[2], r[0], -r[1]]);
        }
        let a = align(&x, &y, k, 64);
        assert_eq!(a.perm, vec![2, 0, 1]);
        assert_eq!(a.sign, vec![-1.0, 1.0, -1.0]);
        let back = apply(&y, k, &a);
        assert_eq!(&back[..k], &x[(n - 1) * k..n * k]);
    }
}
