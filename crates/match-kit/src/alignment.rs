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

/// `offset` plus the mean squared distance from each point of `pts` to its
/// nearest in `tree`, or `None` as soon as that is known to exceed `limit`
/// (the terms are not negative, so the sum so far bounds the whole).
fn one_way_within(
    tree: &NearestNeighbors,
    pts: &[f64],
    dim: usize,
    offset: f64,
    limit: f64,
) -> Option<f64> {
    let n = (pts.len() / dim).max(1) as f64;
    let mut sum = 0.0;
    for (i, p) in pts.chunks_exact(dim).enumerate() {
        sum += tree.nearest(p).map_or(0.0, |(_, d2)| d2);
        if i % 64 == 63 && offset + sum / n > limit {
            return None;
        }
    }
    let total = offset + sum / n;
    (total <= limit).then_some(total)
}

/// Options scored at once between two updates of the pruning bound.
const CHUNK: usize = 8;

/// The `beam`-th least finite chamfer of `scored` (infinity if there are
/// fewer).
fn beam_bound(scored: &[Alignment], beam: usize) -> f64 {
    let mut chamfers: Vec<f64> = scored
        .iter()
        .map(|a| a.chamfer)
        .filter(|c| c.is_finite())
        .collect();
    if beam == 0 || chamfers.len() < beam {
        return f64::INFINITY;
    }
    chamfers.sort_by(f64::total_cmp);
    chamfers[beam - 1]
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
    beam_search(xs, k, ys, ky, swappable, beam, true)
}

/// [`hypotheses`], with options whose chamfer is bound to fall outside the
/// beam dropped before it is summed in full (`prune`) or not.
fn beam_search(
    xs: &[f64],
    k: usize,
    ys: &[f64],
    ky: usize,
    swappable: &[bool],
    beam: usize,
    prune: bool,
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
        // The symmetric chamfer of each option, or infinity once it is
        // known to exceed `limit`.
        let score = |columns: Vec<(usize, f64)>, limit: f64| {
            let a = Alignment {
                columns,
                chamfer: 0.0,
            };
            let ya = a.apply(ys, ky);
            let chamfer = one_way_within(tree_x, &ya, dim, 0.0, limit).and_then(|from_y| {
                let tree_y = NearestNeighbors::new(&ya, dim);
                one_way_within(&tree_y, xp, dim, from_y, limit)
            });
            Alignment {
                chamfer: chamfer.unwrap_or(f64::INFINITY),
                ..a
            }
        };
        // The options in fixed chunks, each in parallel; the `beam`-th
        // least chamfer of those scored so far bounds that of all, so an
        // option found above it would be cut anyway.
        let mut scored: Vec<Alignment> = Vec::with_capacity(options.len());
        let mut options = options.into_iter();
        loop {
            let chunk: Vec<_> = options.by_ref().take(beam.max(CHUNK)).collect();
            if chunk.is_empty() {
                break;
            }
            let limit = if prune {
                beam_bound(&scored, beam)
            } else {
                f64::INFINITY
            };
            scored.par_extend(chunk.into_par_iter().map(|columns| score(columns, limit)));
        }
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
    fn pruning_keeps_the_beam_of_the_full_search() {
        // Many near-equal options: every swap allowed, a noisy copy.
        let (n, k) = (500, 6);
        let xs = cloud(3, n, k);
        let ys: Vec<f64> = cloud(4, n, k)
            .iter()
            .zip(&xs)
            .map(|(noise, x)| x + 0.3 * noise)
            .collect();
        for beam in [1, 3, 6] {
            let pruned = beam_search(&xs, k, &ys, k, &[true; 6], beam, true);
            let full = beam_search(&xs, k, &ys, k, &[true; 6], beam, false);
            assert_eq!(pruned.len(), beam);
            for (p, f) in pruned.iter().zip(&full) {
                assert_eq!(p.columns, f.columns, "beam {beam}");
                assert_eq!(p.chamfer.to_bits(), f.chamfer.to_bits(), "beam {beam}");
            }
        }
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
