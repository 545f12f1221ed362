//! What a score is: the vertices evaluated, the score of one map, its
//! per-point errors and how the value was reached.

use serde::{Deserialize, Serialize};

/// How many vertices of `Y` a dense correspondence is evaluated on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum EvalSamples {
    /// A farthest-point sample of this many vertices (all if `Y` has fewer).
    Count(usize),
    /// Every vertex (exactly, with [`Evaluator::score_pair`](super::Evaluator::score_pair); the default).
    #[default]
    All,
}

impl std::str::FromStr for EvalSamples {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        if s == "all" {
            return Ok(EvalSamples::All);
        }
        match s.parse::<usize>() {
            Ok(n) if n > 0 => Ok(EvalSamples::Count(n)),
            _ => Err(format!("expected a positive count or `all`, found `{s}`")),
        }
    }
}

/// Points of the cumulative curve: radii 0 to 0.25 `sqrt(area of X)` in
/// steps of [`CURVE_STEP`] (as Kim et al. 2011 plot it).
pub const CURVE_STEPS: usize = 51;

/// Step of the cumulative curve, in units of `sqrt(area of X)`.
pub const CURVE_STEP: f64 = 0.005;

/// The area under a cumulative curve (of [`CURVE_STEPS`] points, steps of
/// [`CURVE_STEP`]) from 0 to `upto`, divided by `upto`: 1 for a map whose
/// every point is exact, 0 for one whose every point is farther than
/// `upto`. Trapezoids between the curve's points.
pub fn curve_area(curve: &[f64], upto: f64) -> Option<f64> {
    let n = (upto / CURVE_STEP).round() as usize;
    if n == 0 || curve.len() <= n {
        return None;
    }
    // The step cancels: the mean of the n trapezoids' heights.
    let twice: f64 = (0..n).map(|i| curve[i] + curve[i + 1]).sum();
    Some(twice / (2 * n) as f64)
}

/// The score of one correspondence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// The error `D`.
    pub d: f64,
    /// `D / sqrt(area of X)`.
    pub d_normalized: f64,
    /// `D` over the geodesic diameter of `X` ([`Evaluator::diameter`](super::Evaluator::diameter)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d_diameter: Option<f64>,
    /// Mean distance to the ground truth.
    pub direct_mean: f64,
    /// Mean distance to the symmetric ground truth.
    pub symmetric_mean: f64,
    /// Whether the symmetric reading was the smaller.
    pub symmetric: bool,
    /// Number of pairs evaluated.
    pub m: usize,
    /// `curve[i]`: fraction of pairs within `i * 0.005 * sqrt(area)` of their
    /// (direct or symmetric, as chosen) ground truth, `i = 0..=50`.
    pub curve: Vec<f64>,
    /// The curve's normalized area up to 0.1 ([`curve_area`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub auc_010: Option<f64>,
    /// The curve's normalized area up to 0.25.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub auc_025: Option<f64>,
    /// The geodesic engine of the fields (`fmm`, `heat` or `dijkstra`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geodesics: Option<String>,
    /// How the points were chosen and read (absent in records made before
    /// the exact measure: a sample of 512).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub evaluation: Option<Evaluation>,
}

impl Score {
    /// Whether the readings can be a measure's: every distance finite and
    /// non-negative, `D` the chosen reading's mean, the curve a cumulative
    /// fraction, the areas in `[0, 1]`. A record edited by hand (`d =
    /// 1e308`, a negative curve value) fails here and is not tabulated.
    pub fn check(&self) -> std::result::Result<(), String> {
        let distance = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {} is not a distance", shown(v)))
            }
        };
        distance("d", self.d)?;
        distance("d_normalized", self.d_normalized)?;
        distance("direct_mean", self.direct_mean)?;
        distance("symmetric_mean", self.symmetric_mean)?;
        if let Some(v) = self.d_diameter {
            distance("d_diameter", v)?;
        }
        let chosen = if self.symmetric {
            self.symmetric_mean
        } else {
            self.direct_mean
        };
        if (self.d - chosen).abs() > 1e-9 * chosen.max(1.0) {
            return Err(format!(
                "d = {} is not the {} reading's mean {}",
                shown(self.d),
                if self.symmetric {
                    "symmetric"
                } else {
                    "direct"
                },
                shown(chosen)
            ));
        }
        if self.m == 0 {
            return Err("m = 0 points".into());
        }
        let mut previous = 0.0;
        for (i, &c) in self.curve.iter().enumerate() {
            if !(0.0..=1.0).contains(&c) || c < previous {
                return Err(format!(
                    "curve[{i}] = {} is not a cumulative fraction (in [0, 1], never falling)",
                    shown(c)
                ));
            }
            previous = c;
        }
        for (name, v) in [("auc_010", self.auc_010), ("auc_025", self.auc_025)] {
            if let Some(v) = v.filter(|v| !(0.0..=1.0).contains(v)) {
                return Err(format!("{name} = {} is not in [0, 1]", shown(v)));
            }
        }
        Ok(())
    }
}

/// A number in a message: in exponent form when it is very large or small.
fn shown(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The error of each point of a scored correspondence, in the order of its
/// pairs (a dense map's: `Y`'s vertices): the geodesic distance on `X` from
/// the point's image to its ground truth, in the reading the score chose
/// (direct or symmetric). `NaN` where the measure did not read the point (a
/// sampled or estimated score).
#[derive(Clone, Debug, PartialEq)]
pub struct PointErrors(pub Vec<f32>);

impl PointErrors {
    /// Every point read, `errors[k]` the `k`-th.
    pub(crate) fn every(errors: &[f64]) -> Self {
        Self(errors.iter().map(|&e| e as f32).collect())
    }

    /// `len` points, of which those in `sample` were read (`errors[i]` is
    /// point `sample[i]`'s).
    pub(crate) fn at(len: usize, sample: &[u32], errors: &[f64]) -> Self {
        let mut all = vec![f32::NAN; len];
        for (&p, &e) in sample.iter().zip(errors) {
            if let Some(slot) = all.get_mut(p as usize) {
                *slot = e as f32;
            }
        }
        Self(all)
    }

    /// Points read.
    pub fn read(&self) -> usize {
        self.0.iter().filter(|e| !e.is_nan()).count()
    }
}

/// How a score was obtained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Evaluation {
    /// Every point: every vertex of `Y` for a dense map, every pair of a
    /// sparse one.
    Exact {
        /// Whether the reading not chosen was stopped by the bound (its mean
        /// is then a lower bound).
        other_bounded: bool,
        /// Fields computed for this correspondence alone (0 for sparse maps,
        /// whose fields are shared through the cache).
        fields: usize,
        /// Vertices those fields reached.
        work: u64,
        /// Seconds the exact measure of this map took (0 for sparse maps).
        #[serde(default)]
        seconds: f64,
    },
    /// A farthest-point sample of `samples` vertices (`--eval-samples S`).
    Sampled {
        /// Vertices read.
        samples: usize,
    },
    /// The exact measure would have passed its budget: a uniform random
    /// sample of `samples` vertices, and the standard error of `D`.
    Estimated {
        /// Vertices read.
        samples: usize,
        /// Standard error of `D` from the sample.
        standard_error: f64,
        /// Vertices reached by the exact measure's fields before it stopped.
        work: u64,
        /// Seconds the exact attempt and the estimate took.
        #[serde(default)]
        seconds: f64,
    },
}
