//! The error measure of SHREC'10 (Bronstein et al. 2010, section 3):
//!
//! `D = (1/M) min{ sum_k d_X(x_k, x'_k), sum_k d_X(x_k, x''_k) }`
//!
//! for a correspondence `{(y_k, x_k)}` between a transformed shape `Y` and its
//! null `X`, with `x'_k = gt(y_k)` the ground truth and `x''_k = sym(gt(y_k))`
//! the symmetric ground truth: one global choice of the direct or the symmetric
//! reading, not one per point.
//!
//! Distances come from a field on `X` per ground-truth vertex `g` ([`FieldCache`]),
//! read at `x_k` by barycentric interpolation. The symmetric term reads the same
//! field at `sym(x_k)`: `d_X(x_k, sym(g)) = d_X(sym(x_k), g)` because the
//! symmetry is an isometry of `X` (exact for an exactly symmetric mesh), which
//! halves the fields needed. A point `y_k` on a face takes the ground truth of
//! its nearest vertex. [`Evaluator::score_pair`] reads a dense correspondence
//! at every vertex of `Y` ([`crate::exact`]; a seeded random sample with its
//! standard error past the work budget) or at a farthest-point sample of `S`
//! vertices (Euclidean, from vertex 0: deterministic), a sparse one at all
//! its pairs.

mod score;

pub use score::{CURVE_STEP, CURVE_STEPS, EvalSamples, Evaluation, PointErrors, Score, curve_area};

use crate::error::{BenchError, Result};
use crate::exact::{DEFAULT_WORK_BUDGET, ExactReadings, Second, Term, exact_readings};
use crate::fields::FieldCache;
use mesh_core::sampling::{Euclidean, farthest_point_sampling};
use mesh_core::{Correspondence, Density, SurfacePoint, TriMesh};

/// Sweeps of the geodesic diameter's estimate.
const DIAMETER_SWEEPS: usize = 4;

/// Evaluation against one null shape.
#[derive(Debug)]
pub struct Evaluator {
    x: TriMesh,
    sym: Vec<u32>,
    size: f64,
    fields: FieldCache,
    work_budget: u64,
    diameter: f64,
}

/// A score and the chosen reading's per-point errors.
type ScoredPoints = (Score, Vec<f64>);

/// Vertices of the sample a dense map over the exact measure's budget is
/// estimated on.
pub const FALLBACK_SAMPLES: usize = 512;

/// The evaluated pairs of one correspondence: each pair's ground-truth vertex
/// and the vertex weights of its point on `X`.
type Plan = Vec<Term>;

/// `p` on `mesh` as vertex weights.
fn weights(mesh: &TriMesh, p: &SurfacePoint) -> [(u32, f64); 3] {
    match *p {
        SurfacePoint::Vertex(v) => [(v.0, 1.0), (v.0, 0.0), (v.0, 0.0)],
        SurfacePoint::Face { face, bary } => {
            let t = mesh.face(face);
            [(t[0].0, bary[0]), (t[1].0, bary[1]), (t[2].0, bary[2])]
        }
    }
}

impl Evaluator {
    /// Evaluate against `x` with symmetry map `sym` (`sym[v]` the vertex
    /// symmetric to `v`), distances from `fields`.
    pub fn new(x: TriMesh, sym: Vec<u32>, fields: FieldCache) -> Result<Self> {
        let n = x.n_vertices();
        if sym.len() != n || fields.n_vertices() != n {
            let (what, have) = if sym.len() != n {
                ("the symmetry map", sym.len())
            } else {
                ("the distance fields", fields.n_vertices())
            };
            return Err(BenchError::SizeMismatch {
                what,
                have,
                expected: n,
            });
        }
        if let Some(&bad) = sym.iter().find(|&&s| s as usize >= n) {
            return Err(BenchError::OutOfRange {
                what: "symmetry map entry",
                index: bad.into(),
                len: n,
            });
        }
        let size = x.area().sqrt();
        let diameter = geodesic_diameter(fields.engine(), n)?;
        Ok(Self {
            x,
            sym,
            size,
            fields,
            work_budget: DEFAULT_WORK_BUDGET,
            diameter,
        })
    }

    /// The geodesic diameter of `X`, estimated once per null by repeated
    /// farthest-point sweeps: a whole field from vertex 0, then from the
    /// vertex farthest from it, and so on, four fields in all; the largest
    /// distance seen: a lower bound of the true diameter (on a tree, two
    /// sweeps already give it exactly).
    pub fn diameter(&self) -> f64 {
        self.diameter
    }

    /// The values a score derives from `d` and the chosen errors' curve.
    fn readings(&self, d: f64, curve: &[f64]) -> (Option<f64>, Option<f64>, Option<f64>) {
        let per_diameter = (self.diameter > 0.0).then(|| d / self.diameter);
        (
            per_diameter,
            curve_area(curve, 0.1),
            curve_area(curve, 0.25),
        )
    }

    /// Give the exact measure of one dense map at most `work` vertices
    /// reached by its fields (default [`DEFAULT_WORK_BUDGET`]).
    pub fn with_work_budget(mut self, work: u64) -> Self {
        self.work_budget = work;
        self
    }

    /// The null.
    pub fn null(&self) -> &TriMesh {
        &self.x
    }

    /// The field cache.
    pub fn fields(&self) -> &FieldCache {
        &self.fields
    }

    /// The vertices of `y` a dense correspondence is evaluated on.
    pub fn sample(y: &TriMesh, s: EvalSamples) -> Result<Vec<u32>> {
        let n = y.n_vertices();
        match s {
            EvalSamples::Count(k) if k < n => {
                Ok(farthest_point_sampling(&Euclidean::new(y.positions()), k, 0)?.samples)
            }
            _ => Ok((0..n as u32).collect()),
        }
    }

    /// Score `c` (a correspondence from `y` to the null) with ground truth
    /// `labels` (`labels[v]` the null vertex of vertex `v` of `y`); a dense
    /// correspondence is read at the vertices `sample` (from [`Evaluator::sample`]).
    pub fn score(
        &self,
        y: &TriMesh,
        labels: &[u32],
        c: &Correspondence,
        sample: &[u32],
    ) -> Result<Score> {
        self.score_all(y, labels, &[c], sample)?
            .pop()
            .unwrap_or(Err(BenchError::Empty {
                what: "no correspondence",
            }))
    }

    /// Score several correspondences of the same pair (several methods), with
    /// one set of fields reaching every point they need. A correspondence that
    /// does not fit its shapes gets its own error; the others are scored.
    pub fn score_all(
        &self,
        y: &TriMesh,
        labels: &[u32],
        cs: &[&Correspondence],
        sample: &[u32],
    ) -> Result<Vec<Result<Score>>> {
        Ok(self
            .score_sampled(y, labels, cs, sample)?
            .into_iter()
            .map(|r| r.map(|(s, _)| s))
            .collect())
    }

    /// Score several correspondences of one pair as `how` says: with
    /// [`EvalSamples::All`] (the default) every point exactly, dense maps by
    /// the bounded fields of [`crate::exact`] and, past the work budget, by a
    /// seeded random sample with its standard error; with a count, dense maps
    /// on that many farthest-point samples. Sparse maps are read at every
    /// pair either way. Each score says which in its `evaluation`.
    pub fn score_pair(
        &self,
        y: &TriMesh,
        labels: &[u32],
        cs: &[&Correspondence],
        how: EvalSamples,
    ) -> Result<Vec<Result<Score>>> {
        Ok(self
            .score_pair_with_errors(y, labels, cs, how)?
            .into_iter()
            .map(|r| r.map(|(s, _)| s))
            .collect())
    }

    /// [`Evaluator::score_pair`], each score with its [`PointErrors`].
    pub fn score_pair_with_errors(
        &self,
        y: &TriMesh,
        labels: &[u32],
        cs: &[&Correspondence],
        how: EvalSamples,
    ) -> Result<Vec<Result<(Score, PointErrors)>>> {
        self.check_labels(y, labels)?;
        let mut out: Vec<Option<Result<(Score, PointErrors)>>> =
            (0..cs.len()).map(|_| None).collect();
        // Sparse maps, and dense ones under a sample count, share the cache.
        let via_cache: Vec<usize> = (0..cs.len())
            .filter(|&i| cs[i].density == Density::Sparse || how != EvalSamples::All)
            .collect();
        if !via_cache.is_empty() {
            let sample = Evaluator::sample(y, how)?;
            let group: Vec<&Correspondence> = via_cache.iter().map(|&i| cs[i]).collect();
            for (&i, r) in via_cache
                .iter()
                .zip(self.score_sampled(y, labels, &group, &sample)?)
            {
                let c = cs[i];
                out[i] = Some(r.map(|(mut s, errors)| {
                    let errors = match c.density {
                        Density::Sparse => PointErrors::every(&errors),
                        Density::Dense => PointErrors::at(c.pairs.len(), &sample, &errors),
                    };
                    s.evaluation = Some(match c.density {
                        Density::Sparse => Evaluation::Exact {
                            other_bounded: false,
                            fields: 0,
                            work: 0,
                            seconds: 0.0,
                        },
                        Density::Dense => Evaluation::Sampled { samples: s.m },
                    });
                    (s, errors)
                }));
            }
        }
        for i in 0..cs.len() {
            if out[i].is_none() {
                out[i] = Some(self.score_exact(y, labels, cs[i]));
            }
        }
        Ok(out.into_iter().flatten().collect())
    }

    /// One dense map, every vertex, or its fallback estimate.
    fn score_exact(
        &self,
        y: &TriMesh,
        labels: &[u32],
        c: &Correspondence,
    ) -> Result<(Score, PointErrors)> {
        let terms = self.plan(y, labels, c, None)?;
        let engine = self.fields.engine();
        let start = std::time::Instant::now();
        match exact_readings(&self.x, &self.sym, engine, &terms, self.work_budget)? {
            Ok(r) => Ok(self.exact_score(r, start.elapsed().as_secs_f64())),
            Err(over) => {
                let sample = random_sample(y.n_vertices(), FALLBACK_SAMPLES, labels);
                let (mut s, chosen) = self
                    .score_sampled(y, labels, &[c], &sample)?
                    .pop()
                    .unwrap_or(Err(BenchError::Empty {
                        what: "no correspondence",
                    }))?;
                s.evaluation = Some(Evaluation::Estimated {
                    samples: s.m,
                    standard_error: standard_error(&chosen),
                    work: over.work,
                    seconds: start.elapsed().as_secs_f64(),
                });
                let errors = PointErrors::at(c.pairs.len(), &sample, &chosen);
                Ok((s, errors))
            }
        }
    }

    /// The score of exact readings that took `seconds`.
    fn exact_score(&self, r: ExactReadings, seconds: f64) -> (Score, PointErrors) {
        let m = r.first.errors.len();
        let (chosen, first_chosen, other_sum, other_bounded) = match &r.second {
            Second::Complete(second) if second.sum < r.first.sum => {
                (second, false, r.first.sum, false)
            }
            Second::Complete(second) => (&r.first, true, second.sum, false),
            Second::Dismissed { bound } => (&r.first, true, *bound, true),
        };
        // Symmetric chosen: computed first and the first won, or second and
        // the second won.
        let symmetric = r.symmetric_first == first_chosen;
        let (direct_sum, symmetric_sum) = if symmetric {
            (other_sum, chosen.sum)
        } else {
            (chosen.sum, other_sum)
        };
        let d = chosen.sum / m as f64;
        let curve = self.curve(&chosen.errors);
        let (d_diameter, auc_010, auc_025) = self.readings(d, &curve);
        let score = Score {
            d,
            d_normalized: d / self.size,
            d_diameter,
            direct_mean: direct_sum / m as f64,
            symmetric_mean: symmetric_sum / m as f64,
            symmetric,
            m,
            curve,
            auc_010,
            auc_025,
            evaluation: Some(Evaluation::Exact {
                other_bounded,
                fields: r.fields,
                work: r.work,
                seconds,
            }),
            geodesics: Some(self.fields.engine().method().name().to_string()),
        };
        (score, PointErrors::every(&chosen.errors))
    }

    /// The cumulative curve of per-point errors.
    fn curve(&self, errors: &[f64]) -> Vec<f64> {
        let m = errors.len().max(1) as f64;
        (0..CURVE_STEPS)
            .map(|i| {
                let r = i as f64 * CURVE_STEP * self.size;
                errors.iter().filter(|&&e| e <= r).count() as f64 / m
            })
            .collect()
    }

    fn check_labels(&self, y: &TriMesh, labels: &[u32]) -> Result<()> {
        if labels.len() != y.n_vertices() {
            return Err(BenchError::SizeMismatch {
                what: "labels",
                have: labels.len(),
                expected: y.n_vertices(),
            });
        }
        let n = self.x.n_vertices() as u32;
        if let Some(&bad) = labels.iter().find(|&&g| g >= n) {
            return Err(BenchError::OutOfRange {
                what: "label",
                index: bad.into(),
                len: n as usize,
            });
        }
        Ok(())
    }

    /// The evaluated pairs of `c` (checked against its shapes): those of the
    /// vertices `sample` of a dense map, else every pair.
    fn plan(
        &self,
        y: &TriMesh,
        labels: &[u32],
        c: &Correspondence,
        sample: Option<&[u32]>,
    ) -> Result<Plan> {
        c.validate(y, &self.x)?;
        let pairs: Vec<&(SurfacePoint, SurfacePoint)> = match sample {
            Some(sample) => sample
                .iter()
                .map(|&v| {
                    c.pairs.get(v as usize).ok_or(BenchError::OutOfRange {
                        what: "sample vertex",
                        index: v.into(),
                        len: c.pairs.len(),
                    })
                })
                .collect::<Result<_>>()?,
            None => c.pairs.iter().collect(),
        };
        Ok(pairs
            .iter()
            .map(|(p, x)| (labels[p.nearest_vertex(y).idx()], weights(&self.x, x)))
            .collect())
    }

    /// Score on the cache's fields: dense maps at `sample`, sparse ones at
    /// every pair; each score with the chosen reading's per-point errors.
    fn score_sampled(
        &self,
        y: &TriMesh,
        labels: &[u32],
        cs: &[&Correspondence],
        sample: &[u32],
    ) -> Result<Vec<Result<ScoredPoints>>> {
        self.check_labels(y, labels)?;
        // Per correspondence: its evaluated pairs as (ground truth, weights of
        // x_k), or why it cannot be scored.
        let plans: Vec<Result<Plan>> = cs
            .iter()
            .map(|c| match c.density {
                Density::Dense => self.plan(y, labels, c, Some(sample)),
                Density::Sparse => self.plan(y, labels, c, None),
            })
            .collect();
        // One field per ground-truth vertex, reaching every x_k and sym(x_k).
        let mut requests: Vec<(u32, Vec<u32>)> = Vec::new();
        for plan in plans.iter().flatten() {
            for &(g, w) in plan {
                let mut t = Vec::with_capacity(6);
                for &(v, _) in &w {
                    t.push(v);
                    t.push(self.sym[v as usize]);
                }
                requests.push((g, t));
            }
        }
        let rows = self.fields.fields(&requests)?;
        let by_source: std::collections::HashMap<u32, &Vec<f32>> = requests
            .iter()
            .zip(&rows)
            .map(|((g, _), r)| (*g, r.as_ref()))
            .collect();
        Ok(plans
            .into_iter()
            .map(|plan| plan.and_then(|p| self.finish(&p, &by_source)))
            .collect())
    }

    fn finish(
        &self,
        plan: &[Term],
        rows: &std::collections::HashMap<u32, &Vec<f32>>,
    ) -> Result<ScoredPoints> {
        let mut direct = Vec::with_capacity(plan.len());
        let mut symmetric = Vec::with_capacity(plan.len());
        for (g, w) in plan {
            let row = rows.get(g).ok_or(BenchError::MissingField { vertex: *g })?;
            let d: f64 = w.iter().map(|&(v, a)| a * f64::from(row[v as usize])).sum();
            let s: f64 = w
                .iter()
                .map(|&(v, a)| a * f64::from(row[self.sym[v as usize] as usize]))
                .sum();
            if !(d.is_finite() && s.is_finite()) {
                return Err(BenchError::Unreachable);
            }
            direct.push(d);
            symmetric.push(s);
        }
        let m = direct.len();
        if m == 0 {
            return Err(BenchError::Empty {
                what: "the correspondence has no pair",
            });
        }
        let (sd, ss): (f64, f64) = (direct.iter().sum(), symmetric.iter().sum());
        let use_sym = ss < sd;
        let chosen = if use_sym { symmetric } else { direct };
        let d = sd.min(ss) / m as f64;
        let curve = self.curve(&chosen);
        let (d_diameter, auc_010, auc_025) = self.readings(d, &curve);
        let score = Score {
            d,
            d_normalized: d / self.size,
            d_diameter,
            direct_mean: sd / m as f64,
            symmetric_mean: ss / m as f64,
            symmetric: use_sym,
            m,
            curve,
            auc_010,
            auc_025,
            evaluation: None,
            geodesics: Some(self.fields.engine().method().name().to_string()),
        };
        Ok((score, chosen))
    }
}

/// The largest distance of [`DIAMETER_SWEEPS`] farthest-point sweeps from
/// vertex 0 (unreachable vertices ignored).
fn geodesic_diameter(engine: &geodesics::Engine, n: usize) -> Result<f64> {
    let mut row = vec![0.0; n];
    let mut from = 0u32;
    let mut best = 0.0f64;
    for _ in 0..DIAMETER_SWEEPS.min(n) {
        engine.distances(&[geodesics::Source::Vertex(from)], &mut row)?;
        let (far, d) = row
            .iter()
            .enumerate()
            .filter(|(_, d)| d.is_finite())
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map_or((0, 0.0), |(v, d)| (v as u32, *d));
        best = best.max(d);
        if far == from {
            break;
        }
        from = far;
    }
    Ok(best)
}

/// The standard error of the mean of `e`.
fn standard_error(e: &[f64]) -> f64 {
    let n = e.len() as f64;
    if n < 2.0 {
        return f64::INFINITY;
    }
    let mean = e.iter().sum::<f64>() / n;
    let var = e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (var / n).sqrt()
}

/// `k` of the vertices `0..n`, uniformly at random without replacement,
/// seeded by the pair's ground truth so that a pair always gets the same
/// sample.
fn random_sample(n: usize, k: usize, labels: &[u32]) -> Vec<u32> {
    use rand::SeedableRng;
    // FNV-1a of the labels: the same pair, the same seed.
    let seed = labels.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &l| {
        (h ^ u64::from(l)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut v: Vec<u32> = rand::seq::index::sample(&mut rng, n, k.min(n))
        .into_iter()
        .map(|i| i as u32)
        .collect();
    v.sort_unstable();
    v
}
