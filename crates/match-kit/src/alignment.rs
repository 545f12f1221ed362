//! The order and signs of eigenfunctions between two shapes.
//!
//! Eigenfunctions are defined up to sign, and two with close eigenvalues may
//! come in either order. [`hypotheses`] searches both: dimension by
//! dimension, every kept hypothesis is extended by each admissible column of
//! Y (the same one, or a neighbour when the two eigenvalues are close on one
//! shape) with each sign, scored by the Chamfer distance between the two
//! shapes' descriptor clouds restricted to the dimensions fixed so far, and
//! the best `beam` are kept. On an intrinsically symmetric shape an
//! eigenfunction that is odd under the symmetry has no preferred sign: both
//! extensions score alike and both are kept, so the final hypotheses contain
//! the direct and the mirrored alignment (LB solves its assignment for each;
//! the functional map starts ZoomOut from each).

use mesh_core::knn::NearestNeighbors;
use rayon::prelude::*;

/// Which column of Y's descriptor, with which sign, gives each dimension of
/// X's.
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    /// `(column of Y, sign)` for dimensions `0..k` of X.
    pub columns: Vec<(usize, f64)>,
    /// Chamfer distance between the aligned clouds (mean squared distance to
    /// the nearest point of the other cloud, both ways).
    pub chamfer: f64,
}

impl Alignment {
    /// Y's descriptor of one vertex (`ky` values) in X's dimensions.
    pub fn apply_one(&self, y: &[f64]) -> Vec<f64> {
        self.columns.iter().map(|&(c, s)| s * y[c]).collect()
    }

    /// Y's descriptors (`ky` values per point) in X's dimensions.
    pub fn apply(&self, y: &[f64], ky: usize) -> Vec<f64> {
        y.chunks_exact(ky)
            .flat_map(|p| self.columns.iter().map(move |&(c, s)| s * p[c]))
            .collect()
    }
}

/// Mean squared distance from each point of `pts` to its nearest in `tree`.
fn one_way(tree: &NearestNeighbors, pts: &[f64], dim: usize) -> f64 {
    let n = (pts.len() / dim).max(1) as f64;
    pts.chunks_exact(dim)
        .map(|p| tree.nearest(p).map_or(0.0, |(_, d2)| d2))
        .sum::<f64>()
        / n
}

/// The first `dim` columns of `pts` (`stride` values per point).
fn prefix(pts: &[f64], stride: usize, dim: usize) -> Vec<f64> {
    pts.chunks_exact(stride)
        .flat_map(|p| p[..dim].iter().copied())
        .collect()
}

/// The best `beam` alignments of Y's descriptor cloud `ys` (`ky` values per
/// point, `ky > k`) to X's `xs` (`k` values per point), best first.
/// `swappable[j]` allows columns `j` and `j + 1` of Y to trade places; every
/// hypothesis is a product of such disjoint neighbour swaps with signs.
pub fn hypotheses(
    xs: &[f64],
    k: usize,
    ys: &[f64],
    ky: usize,
    swappable: &[bool],
    beam: usize,
) -> Vec<Alignment> {
    let trees: Vec<(Vec<f64>, NearestNeighbors)> = (1..=k)
        .map(|d| {
            let p = prefix(xs, k, d);
            let t = NearestNeighbors::new(&p, d);
            (p, t)
        })
        .collect();
    let mut kept = vec![Alignment {
        columns: Vec::new(),
        chamfer: 0.0,
    }];
    for j in 0..k {
        let mut options = Vec::new();
        for h in &kept {
            let used = |c: usize| h.columns.iter().any(|&(u, _)| u == c);
            // Swaps are of neighbours only: a column left behind by a swap
            // must be taken at the next step, or it could never be again.
            let columns: Vec<usize> = if j > 0 && !used(j - 1) {
                vec![j - 1]
            } else {
                let swap = j + 1 < ky && swappable.get(j).copied().unwrap_or(false);
                [Some(j), swap.then_some(j + 1)]
                    .into_iter()
                    .flatten()
                    .filter(|&c| c < ky && !used(c))
                    .collect()
            };
            for c in columns {
                for s in [1.0, -1.0] {
                    let mut columns = h.columns.clone();
                    columns.push((c, s));
                    options.push(columns);
                }
            }
        }
        let (xp, tree_x) = &trees[j];
        let dim = j + 1;
        let mut scored: Vec<Alignment> = options
            .into_par_iter()
            .map(|columns| {
                let a = Alignment {
                    columns,
                    chamfer: 0.0,
                };
                let ya = a.apply(ys, ky);
                let tree_y = NearestNeighbors::new(&ya, dim);
                let chamfer = one_way(&tree_y, xp, dim) + one_way(tree_x, &ya, dim);
                Alignment { chamfer, ..a }
            })
            .collect();
        scored.sort_by(|a, b| a.chamfer.total_cmp(&b.chamfer));
        scored.truncate(beam);
        kept = scored;
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cloud whose columns have skewed, distinct distributions.
    fn cloud(seed: u64, n: usize, k: usize) -> Vec<f64> {
        let mut s = seed.wrapping_mul(2654435761).wrapping_add(7);
        (0..n * k)
            .map(|i| {
                let c = (i % k) as f64 + 1.0;
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (s >> 11) as f64 / (1u64 << 53) as f64;
                u.powf(c) / c
            })
            .collect()
    }

    #[test]
    fn signs_and_a_swap_are_recovered() {
        let (n, k) = (600, 4);
        let xs = cloud(1, n, k);
        // Y: X's columns 1 and 2 swapped, signs (-, +, -, +), one extra column.
        let ky = k + 1;
        let truth = [(0usize, -1.0), (2, 1.0), (1, -1.0), (3, 1.0)];
        let mut ys = vec![0.0; n * ky];
        for p in 0..n {
            for (j, &(c, s)) in truth.iter().enumerate() {
                ys[p * ky + c] = s * xs[p * k + j];
            }
            ys[p * ky + k] = 0.01 * p as f64;
        }
        let swappable = [false, true, false, false];
        let h = hypotheses(&xs, k, &ys, ky, &swappable, 4);
        assert_eq!(h[0].columns, truth.to_vec());
        assert!(h[0].chamfer < 1e-12);
        assert!(h[1].chamfer > h[0].chamfer);
        // Every neighbour swap allowed: still found, and the beam stays full.
        let h = hypotheses(&xs, k, &ys, ky, &[true; 4], 4);
        assert_eq!(h.len(), 4);
        assert_eq!(h[0].columns, truth.to_vec());
        // Without the swap allowed, the best has a larger Chamfer distance.
        let h = hypotheses(&xs, k, &ys, ky, &[false; 4], 4);
        assert!(h[0].chamfer > 1e-6);
    }

    #[test]
    fn an_odd_column_keeps_both_signs() {
        // Column 1 is symmetric about 0: both of its signs fit.
        let (n, k) = (400, 2);
        let mut xs = cloud(2, n, k);
        for p in 0..n / 2 {
            xs[(p + n / 2) * k] = xs[p * k];
            xs[(p + n / 2) * k + 1] = -xs[p * k + 1];
        }
        let h = hypotheses(&xs, k, &xs, k, &[false; 2], 4);
        assert!(h[0].chamfer < 1e-12 && h[1].chamfer < 1e-12);
        assert_eq!(h[0].columns[0], (0, 1.0));
        assert_eq!(h[1].columns[0], (0, 1.0));
        assert_ne!(h[0].columns[1].1, h[1].columns[1].1);
    }
}
