//! How a run ended, its record, and the readings a table can show.

use crate::measure::Score;
use dataset::PairKey;
use serde::{Deserialize, Serialize};

/// How a (method, pair) run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Scored.
    Ok,
    /// The method (or its evaluation) returned an error or panicked.
    Failed,
    /// The method ran out of its time.
    Timeout,
}

/// One (method, pair) result, as stored after each run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The method's name.
    pub method: String,
    /// The pair, `NNNN.class.k`.
    pub pair: String,
    /// How it ended.
    pub status: Status,
    /// The error message of a failure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// The score of a success.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub score: Option<Score>,
    /// Seconds spent by the method on the pair (preparation excluded).
    pub seconds: f64,
    /// The method's diagnostics.
    #[serde(default)]
    pub diagnostics: Vec<(String, f64)>,
    /// The settings it was made under (absent in records of older sweeps
    /// and of `runner evaluate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::sweep::Provenance>,
}

impl Record {
    /// Whether the record can be a run's: a finite, non-negative time, a
    /// score that can be a measure's ([`Score::check`]) on a scored run and
    /// none on another.
    pub fn check(&self) -> std::result::Result<(), String> {
        if !(self.seconds.is_finite() && self.seconds >= 0.0) {
            return Err(format!("seconds = {} is not a time", self.seconds));
        }
        match (&self.status, &self.score) {
            (Status::Ok, None) => Err("a scored run without a score".into()),
            (Status::Ok, Some(s)) => s.check(),
            (_, Some(_)) => Err("a run that was not scored has a score".into()),
            (_, None) => Ok(()),
        }
    }

    /// The pair's key, parsed from `pair`.
    pub fn key(&self) -> Option<PairKey> {
        self.pair.parse().ok()
    }
}

/// The reading a table shows: the paper's `D` (the default) or one of the
/// normalized readings the field uses today.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// The mean geodesic error `D`.
    #[default]
    D,
    /// `D / sqrt(area of X)`.
    DSqrtArea,
    /// `D` over the geodesic diameter of `X`.
    DDiameter,
    /// The area under the cumulative curve up to 0.25 (higher is better).
    Auc,
}

impl Measure {
    /// Every reading, in command-line order.
    pub const ALL: [Measure; 4] = [
        Measure::D,
        Measure::DSqrtArea,
        Measure::DDiameter,
        Measure::Auc,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Measure::D => "d",
            Measure::DSqrtArea => "d_sqrt_area",
            Measure::DDiameter => "d_diameter",
            Measure::Auc => "auc",
        }
    }

    /// A pair's value, if its score has it.
    pub fn value(self, s: &Score) -> Option<f64> {
        match self {
            Measure::D => Some(s.d),
            Measure::DSqrtArea => Some(s.d_normalized),
            Measure::DDiameter => s.d_diameter,
            Measure::Auc => s.auc_025,
        }
    }

    /// Whether larger values are better (the AUC), so winners are the largest.
    pub(crate) fn higher_is_better(self) -> bool {
        self == Measure::Auc
    }

    /// Digits the tables print.
    pub fn decimals(self) -> usize {
        match self {
            Measure::D => 2,
            Measure::DSqrtArea | Measure::DDiameter => 4,
            Measure::Auc => 3,
        }
    }

    /// What a cell's mean is, in words.
    pub fn title(self) -> &'static str {
        match self {
            Measure::D => "mean geodesic error D",
            Measure::DSqrtArea => "mean D / sqrt(area of X)",
            Measure::DDiameter => "mean D / geodesic diameter of X",
            Measure::Auc => {
                "mean area under the cumulative error curve up to 0.25 sqrt(area) (higher is better)"
            }
        }
    }
}

impl std::str::FromStr for Measure {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        crate::by_name(s, &Measure::ALL, Measure::name, "measure")
    }
}
