//! A quadratic assignment over candidate labels and its branch-and-bound
//! solver (LB's correspondence, GMDS's initialization).
//!
//! Variables `i = 0..n` (points on Y) each take one of `c` labels (candidate
//! points on X). An assignment `a` costs
//!
//! `E(a) = sum_i U[i][a_i] + sum_{i<j} P[i][j][a_i][a_j]`,
//!
//! with `U, P >= 0`. [`solve`] finds the minimum by depth-first branch and
//! bound:
//!
//! - every unassigned variable `j` keeps, per label `b`, the cost it would add
//!   now: `A[j][b] = U[j][b] + sum_{i assigned} P[i][j][a_i][b]`;
//! - the bound of a partial assignment is its cost plus `sum_j min_b A[j][b]`
//!   over the unassigned `j` (the pairs between unassigned variables, all
//!   `>= 0`, are left out), so it never exceeds the cost of any completion,
//!   and a node whose bound reaches the best complete cost found is pruned;
//! - the next variable is the unassigned one with the largest `min_b A[j][b]`
//!   (the most constrained), its labels tried in increasing `A[j][b]`, so the
//!   first leaf reached is the greedy solution and later ones only improve it.
//!
//! Guarantee: when the search ends within its node budget the result is a
//! global minimum over the `c^n` assignments ([`Solution::optimal`]); when
//! the budget runs out, it is the best assignment found so far. Cost: `O(n c)`
//! per node (updating `A` and the bound); memory `O(n^2 c^2)` for the tables.

/// An instance: `n` variables with `c` labels each.
#[derive(Clone, Debug)]
pub struct Qap {
    n: usize,
    c: usize,
    /// `U[i][a]` at `i * c + a`.
    unary: Vec<f64>,
    /// `P[i][j][a][b]` at `((i * n + j) * c + a) * c + b`, stored for both
    /// orders of `(i, j)`.
    pair: Vec<f64>,
}

impl Qap {
    /// An instance from `unary[i * c + a]` and a pairwise cost `pair(i, a, j, b)`
    /// (called once for each `i < j`, and used for both orders). `None` when
    /// the sizes disagree or a cost is negative, NaN or infinite: the bound
    /// needs finite non-negative costs.
    pub fn new(
        n: usize,
        c: usize,
        unary: Vec<f64>,
        pair: impl Fn(usize, usize, usize, usize) -> f64,
    ) -> Option<Self> {
        if n == 0 || c == 0 || unary.len() != n * c {
            return None;
        }
        if unary.iter().any(|u| !u.is_finite() || *u < 0.0) {
            return None;
        }
        let mut table = vec![0.0; n * n * c * c];
        for i in 0..n {
            for j in i + 1..n {
                for a in 0..c {
                    for b in 0..c {
                        let p = pair(i, a, j, b);
                        if !p.is_finite() || p < 0.0 {
                            return None;
                        }
                        table[((i * n + j) * c + a) * c + b] = p;
                        table[((j * n + i) * c + b) * c + a] = p;
                    }
                }
            }
        }
        Some(Self {
            n,
            c,
            unary,
            pair: table,
        })
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Labels per variable.
    pub fn c(&self) -> usize {
        self.c
    }

    #[inline]
    fn p(&self, i: usize, a: usize, j: usize, b: usize) -> f64 {
        self.pair[((i * self.n + j) * self.c + a) * self.c + b]
    }

    /// The cost `E(a)` of a complete assignment.
    pub fn energy(&self, a: &[usize]) -> f64 {
        let mut e = 0.0;
        for i in 0..self.n {
            e += self.unary[i * self.c + a[i]];
            for j in i + 1..self.n {
                e += self.p(i, a[i], j, a[j]);
            }
        }
        e
    }
}

/// The result of [`solve`].
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The label of every variable.
    pub assignment: Vec<usize>,
    /// Its cost.
    pub energy: f64,
    /// Nodes (partial assignments) visited.
    pub nodes: u64,
    /// Whether the search finished, so that `energy` is the global minimum.
    pub optimal: bool,
}

struct Search<'a> {
    q: &'a Qap,
    /// `A[j][b]` at `j * c + b`.
    add: Vec<f64>,
    label: Vec<Option<usize>>,
    best: Vec<usize>,
    best_energy: f64,
    nodes: u64,
    budget: u64,
}

impl Search<'_> {
    fn min_add(&self, j: usize) -> f64 {
        let c = self.q.c;
        self.add[j * c..j * c + c]
            .iter()
            .fold(f64::INFINITY, |m, &v| m.min(v))
    }

    /// Depth-first search below a partial assignment of cost `g`; false once
    /// the budget is spent.
    fn descend(&mut self, g: f64) -> bool {
        let (n, c) = (self.q.n, self.q.c);
        // The most constrained unassigned variable, and the bound.
        let mut next = None;
        let mut bound = g;
        let mut widest = f64::NEG_INFINITY;
        for j in 0..n {
            if self.label[j].is_none() {
                let m = self.min_add(j);
                bound += m;
                if m > widest {
                    widest = m;
                    next = Some(j);
                }
            }
        }
        let Some(j) = next else {
            if g < self.best_energy {
                self.best_energy = g;
                self.best = self.label.iter().map(|l| l.unwrap_or(0)).collect();
            }
            return true;
        };
        if bound >= self.best_energy {
            return true;
        }
        let mut order: Vec<usize> = (0..c).collect();
        order.sort_by(|&a, &b| self.add[j * c + a].total_cmp(&self.add[j * c + b]));
        for b in order {
            let g_child = g + self.add[j * c + b];
            if g_child >= self.best_energy {
                // Labels come in increasing cost: none of the rest can do better.
                break;
            }
            self.nodes += 1;
            if self.nodes > self.budget {
                return false;
            }
            self.label[j] = Some(b);
            for k in 0..n {
                if self.label[k].is_none() {
                    for d in 0..c {
                        self.add[k * c + d] += self.q.p(j, b, k, d);
                    }
                }
            }
            let finished = self.descend(g_child);
            for k in 0..n {
                if self.label[k].is_none() {
                    for d in 0..c {
                        self.add[k * c + d] -= self.q.p(j, b, k, d);
                    }
                }
            }
            self.label[j] = None;
            if !finished {
                return false;
            }
        }
        true
    }
}

/// Minimize `E` by branch and bound, visiting at most `max_nodes` nodes.
pub fn solve(q: &Qap, max_nodes: u64) -> Solution {
    let mut s = Search {
        q,
        add: q.unary.clone(),
        label: vec![None; q.n],
        best: vec![0; q.n],
        best_energy: f64::INFINITY,
        nodes: 0,
        budget: max_nodes.max(q.n as u64),
    };
    let optimal = s.descend(0.0);
    // Rounding in the incremental tables: report the energy recomputed.
    let energy = q.energy(&s.best);
    Solution {
        assignment: s.best,
        energy,
        nodes: s.nodes,
        optimal,
    }
}

/// The minimum by enumerating all `c^n` assignments (for tests and tiny
/// instances).
pub fn brute_force(q: &Qap) -> Solution {
    let (n, c) = (q.n, q.c);
    let mut a = vec![0usize; n];
    let mut best = a.clone();
    let mut best_energy = f64::INFINITY;
    let mut nodes = 0u64;
    loop {
        nodes += 1;
        let e = q.energy(&a);
        if e < best_energy {
            best_energy = e;
            best = a.clone();
        }
        // Next assignment in mixed-radix order.
        let mut i = 0;
        while i < n {
            a[i] += 1;
            if a[i] < c {
                break;
            }
            a[i] = 0;
            i += 1;
        }
        if i == n {
            break;
        }
    }
    Solution {
        assignment: best,
        energy: best_energy,
        nodes,
        optimal: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform numbers in [0, 1) from a fixed linear congruential sequence.
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A random instance shaped like the matching one: labels are points in
    /// the plane, variables have target distances, unary costs are noisy.
    fn instance(seed: u64, n: usize, c: usize) -> Qap {
        let mut rng = Lcg(seed.wrapping_mul(2654435761).wrapping_add(1));
        let pts: Vec<[f64; 2]> = (0..n * c).map(|_| [rng.next(), rng.next()]).collect();
        let truth: Vec<[f64; 2]> = (0..n).map(|_| [rng.next(), rng.next()]).collect();
        let unary: Vec<f64> = (0..n * c).map(|_| 0.3 * rng.next()).collect();
        let d = |p: [f64; 2], q: [f64; 2]| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
        Qap::new(n, c, unary, |i, a, j, b| {
            (d(truth[i], truth[j]) - d(pts[i * c + a], pts[j * c + b])).abs()
        })
        .expect("valid instance")
    }

    #[test]
    fn branch_and_bound_matches_brute_force() {
        for seed in 0..40 {
            let (n, c) = (2 + (seed as usize % 5), 2 + (seed as usize % 4));
            let q = instance(seed, n, c);
            let bb = solve(&q, u64::MAX);
            let bf = brute_force(&q);
            assert!(bb.optimal);
            assert!(
                (bb.energy - bf.energy).abs() < 1e-9,
                "seed {seed}: {} vs {}",
                bb.energy,
                bf.energy
            );
            assert!((q.energy(&bb.assignment) - bb.energy).abs() < 1e-12);
        }
    }

    #[test]
    fn pruning_visits_far_fewer_nodes_than_enumeration() {
        let q = instance(7, 7, 5);
        let bb = solve(&q, u64::MAX);
        let bf = brute_force(&q);
        assert!((bb.energy - bf.energy).abs() < 1e-9);
        assert_eq!(bf.nodes, 5u64.pow(7));
        assert!(bb.nodes < bf.nodes / 10, "{} nodes", bb.nodes);
    }

    #[test]
    fn a_spent_budget_is_reported_and_still_gives_a_complete_assignment() {
        let q = instance(3, 6, 6);
        let s = solve(&q, 6);
        assert!(!s.optimal);
        assert_eq!(s.assignment.len(), 6);
        assert!(s.energy.is_finite());
        let full = solve(&q, u64::MAX);
        assert!(full.energy <= s.energy + 1e-12);
    }

    #[test]
    fn bad_costs_are_rejected() {
        assert!(Qap::new(2, 2, vec![0.0, 1.0, f64::NAN, 0.0], |_, _, _, _| 0.0).is_none());
        assert!(Qap::new(2, 2, vec![0.0; 4], |_, _, _, _| -1.0).is_none());
        assert!(Qap::new(2, 2, vec![0.0; 3], |_, _, _, _| 0.0).is_none());
        assert!(Qap::new(0, 2, vec![], |_, _, _, _| 0.0).is_none());
    }
}
