//! Records of a sweep and the paper's tables.
//!
//! Tables 1-5 (one per method): rows are the nine classes in the paper's order
//! and Average; columns are strength 1, <=2, <=3, <=4, <=5; a cell is the mean of
//! `D` over the shapes and strengths up to its column. The Average row is the
//! mean of the class cells above it (each class weighs the same, which is the
//! mean over all pairs when none is missing). Table 6 names the method with the
//! smallest cell per row at strength 1, <=3 and <=5; methods equal at two
//! decimals are listed together, in the order the methods were given
//! (`SM2,SM1`).
//!
//! Numbered as the paper's ([`Tables::printed`]): the paper's methods
//! ([`PAPER_METHODS`]) first, each its table, then their winners; then the
//! methods beyond the paper (fm, variants, external methods), each its
//! table, then the winners over all methods. A sweep of the paper's methods
//! alone (or of none of them) has one winners table, after the others.
//!
//! A cell missing some of its pairs (never run, failed or timed out) is marked
//! with `*` and the counts are given under the table; a cell with none shows
//! `-`. Missing pairs are never averaged as zero.

mod format;
mod record;

pub use record::{Measure, Record, Status};

use crate::measure::{Evaluation, Score};
use dataset::{Class, PairKey};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write;

/// One cell of Tables 1-5.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The mean, if any pair was scored.
    pub mean: Option<f64>,
    /// Pairs scored.
    pub scored: usize,
    /// Pairs the cell covers.
    pub expected: usize,
    /// Scored pairs whose `D` is a sample estimate (the exact measure's
    /// budget was passed).
    #[serde(default)]
    pub estimated: usize,
    /// Mean `D / sqrt(area)` of the scored pairs.
    #[serde(default)]
    pub d_sqrt_area: Option<f64>,
    /// Mean `D / diameter` of the scored pairs that have it.
    #[serde(default)]
    pub d_diameter: Option<f64>,
    /// Mean area under the curve up to 0.1.
    #[serde(default)]
    pub auc_010: Option<f64>,
    /// Mean area under the curve up to 0.25.
    #[serde(default)]
    pub auc_025: Option<f64>,
}

impl Cell {
    const EMPTY: Cell = Cell {
        mean: None,
        scored: 0,
        expected: 0,
        estimated: 0,
        d_sqrt_area: None,
        d_diameter: None,
        auc_010: None,
        auc_025: None,
    };

    /// The cell as the tables print it: the mean with `decimals` digits,
    /// `*` if pairs are missing, `~` if some are estimated, `-` if empty.
    pub fn text(&self, decimals: usize) -> String {
        let Some(m) = self.mean else {
            return "-".into();
        };
        let missing = if self.scored < self.expected { "*" } else { "" };
        let estimated = if self.estimated > 0 { "~" } else { "" };
        format!("{m:.decimals$}{missing}{estimated}")
    }
}

/// The table of one method: `cells[row][col]`, rows the classes then Average.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodTable {
    /// The method.
    pub method: String,
    /// Rows in [`Class::ALL`] order, then the Average row; columns strength 1,
    /// <=2, ..., <=5.
    pub cells: Vec<[Cell; 5]>,
    /// The mean cumulative curve of each cell (`curves[row][col]`, the
    /// points of [`Score::curve`]); empty where no pair has one.
    #[serde(default)]
    pub curves: Vec<Vec<Vec<f64>>>,
}

/// Row titles, the paper's.
pub fn row_titles() -> Vec<&'static str> {
    Class::ALL
        .iter()
        .map(|c| c.title())
        .chain(std::iter::once("Average"))
        .collect()
}

/// Column titles of Tables 1-5.
pub const COLUMNS: [&str; 5] = ["1", "<=2", "<=3", "<=4", "<=5"];
/// The methods of the paper, in its order: their tables come first.
pub const PAPER_METHODS: [&str; 5] = ["sm1", "sm2", "lb1", "lb2", "gmds"];

/// Whether `method` is one of the paper's.
pub fn is_paper_method(method: &str) -> bool {
    PAPER_METHODS.contains(&method)
}

/// Which methods a winners table is over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WinnersOf {
    /// The paper's methods only.
    Paper,
    /// Every method of the sweep, beside the paper's.
    All,
    /// Every method of the sweep, which are all of one kind.
    Every,
}

impl WinnersOf {
    /// The caption after the table number.
    pub fn caption(self) -> &'static str {
        match self {
            WinnersOf::Paper => "Winning methods per class among the paper's methods",
            WinnersOf::All => "Winning methods per class among all methods",
            WinnersOf::Every => "Winning methods per class",
        }
    }
}

/// One table as printed, with its number.
#[derive(Clone, Copy, Debug)]
pub enum Printed<'a> {
    /// A method's table.
    Method {
        /// Its number.
        number: usize,
        /// The table.
        table: &'a MethodTable,
    },
    /// A winners table.
    Winners {
        /// Its number.
        number: usize,
        /// Over which methods.
        of: WinnersOf,
        /// Per row, the winners at strength 1, <=3, <=5.
        rows: &'a [[String; 3]],
    },
}

/// Columns of Table 6, as indices into the strength columns.
pub const WINNER_COLUMNS: [usize; 3] = [0, 2, 4];

/// Tables 1-6 of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tables {
    /// Tables 1-5, in the order the methods were given.
    pub methods: Vec<MethodTable>,
    /// The winners over every method: per row, at strength 1, <=3, <=5.
    pub winners: Vec<[String; 3]>,
    /// The winners among the paper's methods, when the sweep has both the
    /// paper's methods and others (empty otherwise: `winners` is then the
    /// only winners table).
    #[serde(default)]
    pub paper_winners: Vec<[String; 3]>,
    /// The reading of the cells' `mean`.
    #[serde(default)]
    pub measure: Measure,
    /// The programs (with their SIMD kernels) that made the tabulated
    /// records, from their provenance.
    #[serde(default)]
    pub programs: Vec<String>,
}

impl Tables {
    /// Aggregate `records` for `methods` over the pairs `expected` (the pairs
    /// the sweep set out to run; records of other pairs are ignored), in `D`.
    pub fn new(records: &[Record], methods: &[String], expected: &[PairKey]) -> Self {
        Self::with_measure(records, methods, expected, Measure::D)
    }

    /// The same in the reading `measure` (Table 6 then takes the largest
    /// cell for the area under the curve, the smallest for the others).
    pub fn with_measure(
        records: &[Record],
        methods: &[String],
        expected: &[PairKey],
        measure: Measure,
    ) -> Self {
        let mut scores: BTreeMap<(&str, PairKey), &Score> = BTreeMap::new();
        let mut programs = std::collections::BTreeSet::new();
        for r in records {
            if let (Status::Ok, Some(s), Some(k)) = (r.status, &r.score, r.key()) {
                if methods.contains(&r.method)
                    && expected.contains(&k)
                    && let Some(p) = &r.provenance
                {
                    programs.insert(p.program.clone());
                }
                scores.insert((r.method.as_str(), k), s);
            }
        }
        let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
        let tables: Vec<MethodTable> = methods
            .iter()
            .map(|m| {
                let mut cells = Vec::new();
                let mut curves = Vec::new();
                for class in Class::ALL {
                    let mut row = [Cell::EMPTY; 5];
                    let mut row_curves = Vec::new();
                    for (col, cell) in row.iter_mut().enumerate() {
                        let keys: Vec<&PairKey> = expected
                            .iter()
                            .filter(|k| k.class == class && usize::from(k.strength) <= col + 1)
                            .collect();
                        let found: Vec<&Score> = keys
                            .iter()
                            .filter_map(|k| scores.get(&(m.as_str(), **k)).copied())
                            .collect();
                        let of = |f: &dyn Fn(&Score) -> Option<f64>| -> Option<f64> {
                            let v: Vec<f64> = found.iter().filter_map(|s| f(s)).collect();
                            mean(&v)
                        };
                        *cell = Cell {
                            mean: of(&|s| measure.value(s)),
                            scored: found.len(),
                            expected: keys.len(),
                            estimated: found
                                .iter()
                                .filter(|s| {
                                    matches!(s.evaluation, Some(Evaluation::Estimated { .. }))
                                })
                                .count(),
                            d_sqrt_area: of(&|s| Some(s.d_normalized)),
                            d_diameter: of(&|s| s.d_diameter),
                            auc_010: of(&|s| s.auc_010),
                            auc_025: of(&|s| s.auc_025),
                        };
                        row_curves.push(mean_curve(found.iter().map(|s| &s.curve)));
                    }
                    cells.push(row);
                    curves.push(row_curves);
                }
                let mut avg = [Cell::EMPTY; 5];
                let mut avg_curves = Vec::new();
                for (col, a) in avg.iter_mut().enumerate() {
                    let of = |f: &dyn Fn(&Cell) -> Option<f64>| -> Option<f64> {
                        let v: Vec<f64> = cells.iter().filter_map(|r| f(&r[col])).collect();
                        mean(&v)
                    };
                    let any = cells.iter().any(|r| r[col].expected > 0);
                    *a = Cell {
                        mean: of(&|c| c.mean),
                        scored: cells.iter().map(|r| r[col].scored).sum(),
                        expected: if any {
                            cells.iter().map(|r| r[col].expected).sum()
                        } else {
                            0
                        },
                        estimated: cells.iter().map(|r| r[col].estimated).sum(),
                        d_sqrt_area: of(&|c| c.d_sqrt_area),
                        d_diameter: of(&|c| c.d_diameter),
                        auc_010: of(&|c| c.auc_010),
                        auc_025: of(&|c| c.auc_025),
                    };
                    avg_curves.push(mean_curve(curves.iter().map(|r: &Vec<Vec<f64>>| &r[col])));
                }
                cells.push(avg);
                curves.push(avg_curves);
                MethodTable {
                    method: m.clone(),
                    cells,
                    curves,
                }
            })
            .collect();
        // The paper's methods first, each group in the order given.
        let mut tables = tables;
        tables.sort_by_key(|t| !is_paper_method(&t.method));
        let paper: Vec<&MethodTable> = tables
            .iter()
            .filter(|t| is_paper_method(&t.method))
            .collect();
        let split = !paper.is_empty() && paper.len() < tables.len();
        let winners = winners_among(&tables.iter().collect::<Vec<_>>(), measure);
        let paper_winners = if split {
            winners_among(&paper, measure)
        } else {
            Vec::new()
        };
        Self {
            methods: tables,
            winners,
            paper_winners,
            measure,
            programs: programs.into_iter().collect(),
        }
    }

    /// Every table in print order with its number: the paper's methods,
    /// their winners (when others follow), the other methods, the winners.
    pub fn printed(&self) -> Vec<Printed<'_>> {
        let mut out = Vec::new();
        let mut number = 0;
        let mut next = || {
            number += 1;
            number
        };
        let (paper, others): (Vec<&MethodTable>, Vec<&MethodTable>) = self
            .methods
            .iter()
            .partition(|t| is_paper_method(&t.method));
        let split = !self.paper_winners.is_empty();
        let first: Vec<&MethodTable> = if split {
            paper
        } else {
            self.methods.iter().collect()
        };
        for table in first {
            out.push(Printed::Method {
                number: next(),
                table,
            });
        }
        if split {
            out.push(Printed::Winners {
                number: next(),
                of: WinnersOf::Paper,
                rows: &self.paper_winners,
            });
            for table in others {
                out.push(Printed::Method {
                    number: next(),
                    table,
                });
            }
        }
        out.push(Printed::Winners {
            number: next(),
            of: if split {
                WinnersOf::All
            } else {
                WinnersOf::Every
            },
            rows: &self.winners,
        });
        out
    }

    /// `method, class: note` for each class cell at strength <=5 that
    /// `note` has something to say of.
    fn cell_notes(&self, note: impl Fn(&Cell) -> Option<String>) -> Vec<String> {
        let titles = row_titles();
        let mut notes = Vec::new();
        for t in &self.methods {
            for (r, row) in t.cells.iter().enumerate().take(Class::ALL.len()) {
                if let Some(n) = note(&row[4]) {
                    notes.push(format!("{}, {}: {n}", t.method, titles[r]));
                }
            }
        }
        notes
    }

    /// Cells missing some of their pairs.
    fn incomplete(&self) -> Vec<String> {
        self.cell_notes(|c| {
            (c.scored < c.expected).then(|| format!("{} of {} pairs scored", c.scored, c.expected))
        })
    }

    /// Cells with estimated pairs.
    fn estimates(&self) -> Vec<String> {
        self.cell_notes(|c| {
            (c.estimated > 0).then(|| format!("{} of {} pairs estimated", c.estimated, c.scored))
        })
    }

    /// Scored pairs whose `D` is an estimate, over every method.
    pub fn estimated_pairs(&self) -> usize {
        self.methods
            .iter()
            .map(|t| t.cells[Class::ALL.len()][4].estimated)
            .sum()
    }
}

/// Per row, the methods of `tables` with the best cell at strength 1, <=3
/// and <=5 (ties at the measure's decimals listed together).
fn winners_among(tables: &[&MethodTable], measure: Measure) -> Vec<[String; 3]> {
    (0..=Class::ALL.len())
        .map(|row| {
            WINNER_COLUMNS.map(|col| {
                let vals: Vec<(&str, f64)> = tables
                    .iter()
                    .filter_map(|t| t.cells[row][col].mean.map(|v| (t.method.as_str(), v)))
                    .collect();
                let scale = 10f64.powi(measure.decimals() as i32);
                let round = |v: f64| {
                    let r = (v * scale).round() as i64;
                    if measure.higher_is_better() { -r } else { r }
                };
                match vals.iter().map(|&(_, v)| round(v)).min() {
                    None => "-".to_string(),
                    Some(best) => vals
                        .iter()
                        .filter(|&&(_, v)| round(v) == best)
                        .map(|&(m, _)| m)
                        .collect::<Vec<_>>()
                        .join(","),
                }
            })
        })
        .collect()
}

/// The pointwise mean of the curves of equal, non-zero length (others
/// ignored, as records made before the curve's finer steps).
fn mean_curve<'a>(curves: impl Iterator<Item = &'a Vec<f64>>) -> Vec<f64> {
    let mut sum: Vec<f64> = Vec::new();
    let mut n = 0usize;
    for c in curves {
        if c.is_empty() || (!sum.is_empty() && c.len() != sum.len()) {
            continue;
        }
        if sum.is_empty() {
            sum = vec![0.0; c.len()];
        }
        for (s, v) in sum.iter_mut().zip(c) {
            *s += v;
        }
        n += 1;
    }
    sum.iter().map(|s| s / n.max(1) as f64).collect()
}
