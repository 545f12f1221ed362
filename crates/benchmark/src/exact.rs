//! The exact measure of a dense map: `D` over every vertex of `Y`, with each
//! reading computed only as far as it can still be the minimum.
//!
//! For vertex `y_k` with ground truth `g_k` and image `x_k`, the direct term
//! is `d_X(x_k, g_k)` and the symmetric one `d_X(sym(x_k), g_k)` (the symmetry
//! is an isometry of `X`, so this is `d_X(x_k, sym(g_k))`). Both are read from
//! a fast-marching field from `g_k`, one per distinct ground-truth vertex,
//! stopped once it has reached the vertices it must read (a good map's
//! images are near their truth, so its fields stay small), streamed in
//! chunks and never stored whole.
//!
//! The readings bound each other. Euclidean distance never exceeds geodesic
//! distance, so `L = sum_k |x_k - g_k|` (barycentric for face points) is a
//! lower bound of a reading's sum. The reading with the smaller bound is
//! computed first, in full; the other is dismissed at once if its bound
//! already exceeds the first's sum, else computed chunk by chunk, sources of
//! the largest bounds first, and stopped as soon as its exact partial sum
//! plus the bounds of what is left passes the first's sum. `D` is unchanged
//! by the stop: a dismissed reading cannot be the minimum.
//!
//! Cost is counted in vertices reached by the fields (deterministic, unlike
//! seconds); past a budget the exact measure gives up and the caller falls
//! back to a sample estimate with its standard error.

use crate::error::{BenchError, Result};
use geodesics::Engine;
use mesh_core::TriMesh;
use std::collections::BTreeMap;
use std::sync::Mutex;

/// The vertex weights of one evaluated point: its ground-truth vertex and
/// the corners (with barycentric weights) of its image on `X`.
pub(crate) type Term = (u32, [(u32, f64); 3]);

/// Default budget of one correspondence's exact measure, in vertices reached
/// by its fields: about 10 s of fast marching at 4 million vertices a second.
pub const DEFAULT_WORK_BUDGET: u64 = 40_000_000;

/// Sources per batch of fields: enough to keep the cores busy, few enough
/// that a reading is stopped soon after its bound passes.
const CHUNK: usize = 256;

/// One reading computed in full.
#[derive(Debug)]
pub(crate) struct Reading {
    /// Per-point distances, in point order.
    pub errors: Vec<f64>,
    /// Their sum.
    pub sum: f64,
}

/// How the second reading ended.
#[derive(Debug)]
pub(crate) enum Second {
    /// Computed in full.
    Complete(Reading),
    /// Stopped: its sum is at least this lower bound, above the first's sum.
    Dismissed {
        /// A lower bound of its sum.
        bound: f64,
    },
}

/// The exact readings of one dense map.
#[derive(Debug)]
pub(crate) struct ExactReadings {
    /// Whether the symmetric reading was computed first.
    pub symmetric_first: bool,
    /// The first reading.
    pub first: Reading,
    /// The second.
    pub second: Second,
    /// Vertices reached by all fields.
    pub work: u64,
    /// Fields computed.
    pub fields: usize,
}

/// Why the exact measure gave up.
#[derive(Debug)]
pub(crate) struct OverBudget {
    /// Vertices reached when it stopped.
    pub work: u64,
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The exact measure of one correspondence's `terms` on `x` (symmetry
/// `sym`), with fields from `engine`, within `budget` vertices reached.
pub(crate) fn exact_readings(
    x: &TriMesh,
    sym: &[u32],
    engine: &Engine,
    terms: &[Term],
    budget: u64,
) -> Result<std::result::Result<ExactReadings, OverBudget>> {
    let mirror = |w: &[(u32, f64); 3]| w.map(|(v, a)| (sym[v as usize], a));
    let bound = |g: u32, w: &[(u32, f64); 3]| -> f64 {
        let p = x.position(mesh_core::VertexId(g));
        w.iter()
            .map(|&(v, a)| a * distance(x.position(mesh_core::VertexId(v)), p))
            .sum()
    };
    let direct: Vec<Term> = terms.to_vec();
    let symmetric: Vec<Term> = terms.iter().map(|(g, w)| (*g, mirror(w))).collect();
    let lb_direct: Vec<f64> = direct.iter().map(|(g, w)| bound(*g, w)).collect();
    let lb_symmetric: Vec<f64> = symmetric.iter().map(|(g, w)| bound(*g, w)).collect();
    let symmetric_first = lb_symmetric.iter().sum::<f64>() < lb_direct.iter().sum::<f64>();
    let (first_terms, second_terms, second_lb) = if symmetric_first {
        (&symmetric, &direct, &lb_direct)
    } else {
        (&direct, &symmetric, &lb_symmetric)
    };
    let mut meter = Meter {
        engine,
        budget,
        work: 0,
        fields: 0,
    };
    let first = match meter.reading(first_terms, None)? {
        Ok(Outcome::Complete(r)) => r,
        Ok(Outcome::Dismissed { .. }) => {
            return Err(BenchError::Internal {
                what: "a reading without a bound to beat was dismissed",
            });
        }
        Err(over) => return Ok(Err(over)),
    };
    let second = match meter.reading(second_terms, Some((second_lb, first.sum)))? {
        Ok(Outcome::Complete(r)) => Second::Complete(r),
        Ok(Outcome::Dismissed { bound }) => Second::Dismissed { bound },
        Err(over) => return Ok(Err(over)),
    };
    Ok(Ok(ExactReadings {
        symmetric_first,
        first,
        second,
        work: meter.work,
        fields: meter.fields,
    }))
}

enum Outcome {
    Complete(Reading),
    Dismissed { bound: f64 },
}

/// Fields computed so far, against the budget.
struct Meter<'a> {
    engine: &'a Engine,
    budget: u64,
    work: u64,
    fields: usize,
}

impl Meter<'_> {
    /// One reading of `terms`; with `stop = (lower bounds, threshold)`, it is
    /// dismissed once its partial sum plus the bounds left exceed the
    /// threshold.
    fn reading(
        &mut self,
        terms: &[Term],
        stop: Option<(&[f64], f64)>,
    ) -> Result<std::result::Result<Outcome, OverBudget>> {
        // Points grouped by their ground-truth vertex: one field each.
        let mut groups: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
        for (k, (g, _)) in terms.iter().enumerate() {
            groups.entry(*g).or_default().push(k);
        }
        let mut order: Vec<(u32, Vec<usize>)> = groups.into_iter().collect();
        // With a stop: the largest bounds first (the partial sum grows
        // fastest), and the bound of what is left after each chunk.
        let mut left_after: Vec<f64> = Vec::new();
        if let Some((lb, _)) = stop {
            let group_bound = |ks: &[usize]| ks.iter().map(|&k| lb[k]).sum::<f64>();
            order.sort_by(|a, b| group_bound(&b.1).total_cmp(&group_bound(&a.1)));
            let chunk_bounds: Vec<f64> = order
                .chunks(CHUNK)
                .map(|c| c.iter().map(|(_, ks)| group_bound(ks)).sum())
                .collect();
            left_after = (0..chunk_bounds.len())
                .map(|c| chunk_bounds[c + 1..].iter().sum())
                .collect();
            let total: f64 = chunk_bounds.iter().sum();
            if let Some((_, threshold)) = stop
                && total > threshold
            {
                return Ok(Ok(Outcome::Dismissed { bound: total }));
            }
        }
        let mut errors = vec![f64::NAN; terms.len()];
        let mut done = 0.0;
        for (c, chunk) in order.chunks(CHUNK).enumerate() {
            let requests: Vec<(u32, Vec<u32>)> = chunk
                .iter()
                .map(|(g, ks)| {
                    let mut t: Vec<u32> = ks
                        .iter()
                        .flat_map(|&k| terms[k].1.iter().map(|&(v, _)| v))
                        .collect();
                    t.sort_unstable();
                    t.dedup();
                    (*g, t)
                })
                .collect();
            let read: Mutex<Vec<(usize, f64)>> = Mutex::new(Vec::new());
            let reached: Mutex<u64> = Mutex::new(0);
            self.engine.rows_until(&requests, |i, row, finite| {
                let finite = finite as u64;
                let values: Vec<(usize, f64)> = chunk[i]
                    .1
                    .iter()
                    .map(|&k| {
                        let d: f64 = terms[k].1.iter().map(|&(v, a)| a * row[v as usize]).sum();
                        (k, d)
                    })
                    .collect();
                if let Ok(mut r) = read.lock() {
                    r.extend(values);
                }
                if let Ok(mut w) = reached.lock() {
                    *w += finite;
                }
            })?;
            self.fields += chunk.len();
            self.work += reached.into_inner().unwrap_or(0);
            for (k, d) in read.into_inner().unwrap_or_default() {
                errors[k] = d;
            }
            // Sums in point order, so that the result does not depend on
            // which thread finished first.
            for (_, ks) in chunk {
                for &k in ks {
                    let d = errors[k];
                    if !d.is_finite() {
                        return Err(BenchError::Unreachable);
                    }
                    done += d;
                }
            }
            if let Some((_, threshold)) = stop {
                let bound = done + left_after[c];
                if bound > threshold {
                    return Ok(Ok(Outcome::Dismissed { bound }));
                }
            }
            if self.work > self.budget {
                return Ok(Err(OverBudget { work: self.work }));
            }
        }
        let sum = errors.iter().sum();
        Ok(Ok(Outcome::Complete(Reading { errors, sum })))
    }
}
