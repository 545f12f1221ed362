//! The search of eigenvector orders and signs by the symmetric Chamfer
//! distance between two small point sets (step 2 of the crate doc).
//!
//! Every order and sign of the first columns is an alignment; the `count`
//! with the least distance are kept. Branch and bound makes it affordable:
//! a lower bound on each alignment's distance comes from the first
//! `BOUND_COORDINATES` (three) coordinates alone (a point's nearest squared
//! distance in a few coordinates is at most its distance in all of them),
//! and an alignment fixes those coordinates by a few of its columns and
//! signs, so one bound serves all the alignments that agree there. The
//! alignments are scored in the order of their bounds, each dropped as
//! soon as its partial sum plus the bound on its remaining terms passes the
//! `count`-th least distance so far; the search ends at the first bound
//! that passes it. Only alignments that could not be kept are dropped, so
//! the result is that of scoring every alignment in full.

use crate::align::Alignment;
use mesh_core::knn::NearestNeighbors;
use std::collections::HashMap;

/// Coordinates the lower bounds read: the first, where the commute-time
/// embedding puts most of its spread.
const BOUND_COORDINATES: usize = 3;

/// Relative margin by which a lower bound must pass the search's bound
/// before an alignment is dropped on it: a bound's terms are summed in
/// another order than the distance's, so the two can differ in the last
/// bits.
const BOUND_MARGIN: f64 = 1e-10;

/// How the first coordinates of a moved point are read from the point:
/// coordinate `c` is column `key[c].0` of it, negated if `key[c].1`.
type Key = Vec<(usize, bool)>;

/// Lower bounds on one direction of the Chamfer distance: for each
/// [`Key`] met, the suffix sums of the points' terms in the first
/// coordinates (`suffix[i]` bounds what points `i..` add to the distance).
struct SuffixBounds<'a> {
    /// The moved points (`k` columns), before the alignment.
    from: &'a [f64],
    /// The first coordinates of the searched set; rows with a non-finite
    /// value anywhere are left out, as the full search leaves them out.
    near: NearestNeighbors,
    k: usize,
    /// Divides each term, as in the distance.
    count: f64,
    /// Where each key's sums are in `suffixes`.
    index: HashMap<Key, usize>,
    suffixes: Vec<Vec<f64>>,
}

impl<'a> SuffixBounds<'a> {
    fn new(from: &'a [f64], searched: &[f64], k: usize) -> Self {
        let low = BOUND_COORDINATES.min(k);
        let rows: Vec<f64> = searched
            .chunks_exact(k)
            .flat_map(|r| {
                let finite = r.iter().all(|c| c.is_finite());
                r[..low]
                    .iter()
                    .map(move |&c| if finite { c } else { f64::NAN })
            })
            .collect();
        Self {
            from,
            near: NearestNeighbors::new(&rows, low),
            k,
            count: (from.len() / k).max(1) as f64,
            index: HashMap::new(),
            suffixes: Vec::new(),
        }
    }

    /// The place of `key`'s suffix sums, computed unless they are known.
    fn add(&mut self, key: Key) -> usize {
        if let Some(&at) = self.index.get(&key) {
            return at;
        }
        let mut q = vec![0.0; key.len()];
        let terms: Vec<f64> = self
            .from
            .chunks_exact(self.k)
            .map(|p| {
                // A point the full search cannot move has no term there.
                if !p.iter().all(|c| c.is_finite()) {
                    return 0.0;
                }
                for (qc, &(column, negative)) in q.iter_mut().zip(&key) {
                    *qc = if negative { -p[column] } else { p[column] };
                }
                self.near.nearest(&q).map_or(0.0, |(_, d2)| d2) / self.count
            })
            .collect();
        let mut suffix = vec![0.0; terms.len() + 1];
        for i in (0..terms.len()).rev() {
            suffix[i] = suffix[i + 1] + terms[i];
        }
        self.index.insert(key, self.suffixes.len());
        self.suffixes.push(suffix);
        self.suffixes.len() - 1
    }
}

/// Every ordering of `0..n` (Heap's algorithm), `n!` of them.
fn permutations(n: usize) -> Vec<Vec<usize>> {
    fn heap(m: usize, p: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if m <= 1 {
            out.push(p.clone());
            return;
        }
        for i in 0..m {
            heap(m - 1, p, out);
            let j = if m.is_multiple_of(2) { i } else { 0 };
            p.swap(j, m - 1);
        }
    }
    let mut out = Vec::new();
    heap(n, &mut (0..n).collect(), &mut out);
    out
}

/// Every order and sign of the first `searched` columns on top of `base`,
/// in a fixed order (which breaks ties between equal distances).
fn alignments(base: &Alignment, k: usize, searched: usize) -> Vec<Alignment> {
    let s = searched.min(k);
    let mut out = Vec::new();
    for order in permutations(s) {
        for mask in 0..(1usize << s) {
            let mut trial = base.clone();
            for j in 0..s {
                trial.perm[j] = order[j];
                trial.sign[j] = if mask >> j & 1 == 1 { -1.0 } else { 1.0 };
            }
            // The first `s` columns of X must be the images of Y's first `s`.
            if (s..k).any(|j| trial.perm[j] < s) {
                continue;
            }
            out.push(trial);
        }
    }
    out
}

/// The `count` alignments with the smallest symmetric Chamfer distance
/// between the point sets `x` and `y` (`k` columns each), least first (ties
/// in the order of enumeration: signs within orders), over every order and sign of the first
/// `searched` columns (the others keep `base`'s choice). Both directions
/// search a tree built once: `y` moved onto `x`, and `x` moved back by the
/// inverse alignment onto `y`.
pub fn best_by_chamfer(
    x: &[f64],
    y: &[f64],
    k: usize,
    searched: usize,
    base: &Alignment,
    count: usize,
) -> Vec<(Alignment, f64)> {
    let (tree_x, tree_y) = (NearestNeighbors::new(x, k), NearestNeighbors::new(y, k));
    let (nx, ny) = ((x.len() / k).max(1) as f64, (y.len() / k).max(1) as f64);
    let trials = alignments(base, k, searched);
    let low = BOUND_COORDINATES.min(k);
    // X's coordinate `c` of a moved point of Y is Y's column `j` with
    // `perm[j] = c`; Y's coordinate `j` of a moved point of X is X's column
    // `perm[j]`.
    let onto_x_key = |t: &Alignment| -> Key {
        (0..low)
            .map(|c| {
                let j = t.perm.iter().position(|&p| p == c).unwrap_or(c);
                (j, t.sign[j] < 0.0)
            })
            .collect()
    };
    let onto_y_key =
        |t: &Alignment| -> Key { (0..low).map(|j| (t.perm[j], t.sign[j] < 0.0)).collect() };
    let (mut onto_x, mut onto_y) = (SuffixBounds::new(y, x, k), SuffixBounds::new(x, y, k));
    // Each trial's suffix sums, both ways.
    let bounds: Vec<(&[f64], &[f64])> = {
        let places: Vec<(usize, usize)> = trials
            .iter()
            .map(|t| (onto_x.add(onto_x_key(t)), onto_y.add(onto_y_key(t))))
            .collect();
        let (onto_x, onto_y) = (&onto_x.suffixes, &onto_y.suffixes);
        places
            .into_iter()
            .map(|(a, b)| (onto_x[a].as_slice(), onto_y[b].as_slice()))
            .collect()
    };
    let lower: Vec<f64> = bounds.iter().map(|(a, b)| a[0] + b[0]).collect();
    let mut by_bound: Vec<usize> = (0..trials.len()).collect();
    by_bound.sort_by(|&a, &b| lower[a].total_cmp(&lower[b]).then(a.cmp(&b)));
    let passes = |lower: f64, bound: f64| lower > bound + BOUND_MARGIN * bound.abs();

    // The distance of trial `i`, or `None` once it is known to pass `bound`.
    let chamfer = |i: usize, bound: f64| -> Option<f64> {
        let trial = &trials[i];
        let (y_rest, x_rest) = bounds[i];
        let mut q = vec![0.0; k];
        let mut total = 0.0;
        for (p, r) in y.chunks_exact(k).enumerate() {
            for j in 0..k {
                q[trial.perm[j]] = trial.sign[j] * r[j];
            }
            total += tree_x.nearest(&q).map_or(0.0, |(_, d2)| d2) / ny;
            if total > bound || passes(total + y_rest[p + 1] + x_rest[0], bound) {
                return None;
            }
        }
        for (p, r) in x.chunks_exact(k).enumerate() {
            for j in 0..k {
                q[j] = trial.sign[j] * r[trial.perm[j]];
            }
            total += tree_y.nearest(&q).map_or(0.0, |(_, d2)| d2) / nx;
            if total > bound || passes(total + x_rest[p + 1], bound) {
                return None;
            }
        }
        Some(total)
    };
    let count = count.max(1);
    // `(distance, trial)`, least first, ties by trial.
    let mut kept: Vec<(f64, usize)> = Vec::with_capacity(count + 1);
    for i in by_bound {
        let bound = if kept.len() < count {
            f64::INFINITY
        } else {
            kept[count - 1].0
        };
        if passes(lower[i], bound) {
            // Every later trial's bound is at least this one's.
            break;
        }
        if let Some(c) = chamfer(i, bound) {
            let at = kept.partition_point(|&(d, j)| d < c || (d == c && j < i));
            kept.insert(at, (c, i));
            kept.truncate(count);
        }
    }
    kept.into_iter()
        .map(|(c, i)| (trials[i].clone(), c))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::align::{apply, apply_inverse};

    #[test]
    fn every_order_is_listed_once() {
        let mut all = permutations(4);
        assert_eq!(all.len(), 24);
        all.sort();
        all.dedup();
        assert_eq!(all.len(), 24);
    }

    fn identity(k: usize) -> Alignment {
        Alignment {
            perm: (0..k).collect(),
            sign: vec![1.0; k],
            ambiguous: vec![false; k],
            cost: 0.0,
        }
    }

    #[test]
    fn the_chamfer_search_finds_a_reordered_and_signed_copy() {
        // A curve in four dimensions; Y is X with its columns reordered
        // (2, 0, 3, 1) and signs (+, -, -, +), its rows reversed.
        let (n, k) = (300, 4);
        let mut x = Vec::with_capacity(n * k);
        for i in 0..n {
            let t = i as f64 / n as f64 * 6.0;
            x.extend([
                t.sin() + 0.2 * t,
                (1.3 * t).cos(),
                0.3 * t * t - 1.0,
                (2.1 * t).sin(),
            ]);
        }
        let mut y = Vec::with_capacity(n * k);
        for i in (0..n).rev() {
            let r = &x[i * k..i * k + k];
            y.extend([r[2], -r[0], -r[3], r[1]]);
        }
        let best = best_by_chamfer(&x, &y, k, k, &identity(k), 3);
        assert_eq!(best.len(), 3);
        assert_eq!(best[0].0.perm, vec![2, 0, 3, 1]);
        assert_eq!(best[0].0.sign, vec![1.0, -1.0, -1.0, 1.0]);
        assert!(best[0].1 < 1e-20, "{}", best[0].1);
        assert!(best[1].1 > 0.01, "{}", best[1].1);
        assert_eq!(apply_inverse(&apply(&y, k, &best[0].0), k, &best[0].0), y);
    }

    /// Every alignment scored in full, least first, ties by enumeration.
    fn exhaustive(x: &[f64], y: &[f64], k: usize, count: usize) -> Vec<(Alignment, f64)> {
        let (tree_x, tree_y) = (NearestNeighbors::new(x, k), NearestNeighbors::new(y, k));
        let (nx, ny) = ((x.len() / k) as f64, (y.len() / k) as f64);
        let mut scored: Vec<(Alignment, f64)> = alignments(&identity(k), k, k)
            .into_iter()
            .map(|t| {
                let mut total = 0.0;
                for r in apply(y, k, &t).chunks_exact(k) {
                    total += tree_x.nearest(r).map_or(0.0, |(_, d2)| d2) / ny;
                }
                for r in apply_inverse(x, k, &t).chunks_exact(k) {
                    total += tree_y.nearest(r).map_or(0.0, |(_, d2)| d2) / nx;
                }
                (t, total)
            })
            .collect();
        // A stable sort keeps the enumeration order among ties.
        scored.sort_by(|a, b| a.1.total_cmp(&b.1));
        scored.truncate(count);
        scored
    }

    #[test]
    fn the_bounds_drop_only_alignments_that_could_not_be_kept() {
        // Two noisy samplings of one closed curve in five dimensions, whose
        // columns weigh less and less (as a commute-time embedding's do):
        // many alignments lie close together. A point of Y with a
        // non-finite coordinate takes part in neither search.
        let (n, k) = (150, 5);
        let mut state = 17u64;
        let mut noise = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.05
        };
        let mut curve = |t: f64| -> Vec<f64> {
            (0..k)
                .map(|c| ((c + 1) as f64 * t + c as f64).sin() / (c + 1) as f64 + noise())
                .collect()
        };
        let x: Vec<f64> = (0..n)
            .flat_map(|i| curve(i as f64 / n as f64 * std::f64::consts::TAU))
            .collect();
        let mut y: Vec<f64> = (0..n)
            .flat_map(|i| curve((i as f64 + 0.5) / n as f64 * std::f64::consts::TAU))
            .collect();
        y[3 * k + 4] = f64::NAN;
        for count in [1, 16, 100] {
            let got = best_by_chamfer(&x, &y, k, k, &identity(k), count);
            assert_eq!(got, exhaustive(&x, &y, k, count), "count {count}");
        }
    }
}
