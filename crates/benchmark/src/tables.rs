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
//! A cell missing some of its pairs (never run, failed or timed out) is marked
//! with `*` and the counts are given under the table; a cell with none shows
//! `-`. Missing pairs are never averaged as zero.

use crate::measure::{Evaluation, Score};
use dataset::{Class, PairKey};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write;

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
}

impl Record {
    /// The pair's key, parsed from `pair`.
    pub fn key(&self) -> Option<PairKey> {
        self.pair.parse().ok()
    }
}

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
}

impl Cell {
    const EMPTY: Cell = Cell {
        mean: None,
        scored: 0,
        expected: 0,
        estimated: 0,
    };

    fn text(&self) -> String {
        let Some(m) = self.mean else {
            return "-".into();
        };
        let missing = if self.scored < self.expected { "*" } else { "" };
        let estimated = if self.estimated > 0 { "~" } else { "" };
        format!("{m:.2}{missing}{estimated}")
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
}

/// Row titles, the paper's.
pub fn row_titles() -> Vec<&'static str> {
    Class::ALL
        .iter()
        .map(|c| c.title())
        .chain(std::iter::once("Average"))
        .collect()
}

const COLUMNS: [&str; 5] = ["1", "<=2", "<=3", "<=4", "<=5"];
/// Columns of Table 6, as indices into the strength columns.
const WINNER_COLUMNS: [usize; 3] = [0, 2, 4];

/// Tables 1-6 of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tables {
    /// Tables 1-5, in the order the methods were given.
    pub methods: Vec<MethodTable>,
    /// Table 6: per row, the winners at strength 1, <=3, <=5.
    pub winners: Vec<[String; 3]>,
}

impl Tables {
    /// Aggregate `records` for `methods` over the pairs `expected` (the pairs
    /// the sweep set out to run; records of other pairs are ignored).
    pub fn new(records: &[Record], methods: &[String], expected: &[PairKey]) -> Self {
        // (D, whether it is an estimate) per (method, pair).
        let mut d: BTreeMap<(&str, PairKey), (f64, bool)> = BTreeMap::new();
        for r in records {
            if let (Status::Ok, Some(s), Some(k)) = (r.status, &r.score, r.key()) {
                let estimated = matches!(s.evaluation, Some(Evaluation::Estimated { .. }));
                d.insert((r.method.as_str(), k), (s.d, estimated));
            }
        }
        let tables: Vec<MethodTable> = methods
            .iter()
            .map(|m| {
                let mut cells = Vec::new();
                for class in Class::ALL {
                    let mut row = [Cell::EMPTY; 5];
                    for (col, cell) in row.iter_mut().enumerate() {
                        let keys: Vec<&PairKey> = expected
                            .iter()
                            .filter(|k| k.class == class && usize::from(k.strength) <= col + 1)
                            .collect();
                        let found: Vec<(f64, bool)> = keys
                            .iter()
                            .filter_map(|k| d.get(&(m.as_str(), **k)).copied())
                            .collect();
                        let vals: Vec<f64> = found.iter().map(|&(v, _)| v).collect();
                        *cell = Cell {
                            mean: (!vals.is_empty())
                                .then(|| vals.iter().sum::<f64>() / vals.len() as f64),
                            scored: vals.len(),
                            expected: keys.len(),
                            estimated: found.iter().filter(|&&(_, e)| e).count(),
                        };
                    }
                    cells.push(row);
                }
                let mut avg = [Cell::EMPTY; 5];
                for (col, a) in avg.iter_mut().enumerate() {
                    let present: Vec<f64> = cells.iter().filter_map(|r| r[col].mean).collect();
                    let any = cells.iter().any(|r| r[col].expected > 0);
                    *a = Cell {
                        mean: (!present.is_empty())
                            .then(|| present.iter().sum::<f64>() / present.len() as f64),
                        scored: cells.iter().map(|r| r[col].scored).sum(),
                        expected: if any {
                            cells.iter().map(|r| r[col].expected).sum()
                        } else {
                            0
                        },
                        estimated: cells.iter().map(|r| r[col].estimated).sum(),
                    };
                }
                cells.push(avg);
                MethodTable {
                    method: m.clone(),
                    cells,
                }
            })
            .collect();
        let winners = (0..=Class::ALL.len())
            .map(|row| {
                WINNER_COLUMNS.map(|col| {
                    let vals: Vec<(&str, f64)> = tables
                        .iter()
                        .filter_map(|t| t.cells[row][col].mean.map(|v| (t.method.as_str(), v)))
                        .collect();
                    let round = |v: f64| (v * 100.0).round() as i64;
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
            .collect();
        Self {
            methods: tables,
            winners,
        }
    }

    fn incomplete(&self) -> Vec<String> {
        let titles = row_titles();
        let mut notes = Vec::new();
        for t in &self.methods {
            for (r, row) in t.cells.iter().enumerate() {
                let c = row[4];
                if c.scored < c.expected && r < Class::ALL.len() {
                    notes.push(format!(
                        "{}, {}: {} of {} pairs scored",
                        t.method, titles[r], c.scored, c.expected
                    ));
                }
            }
        }
        notes
    }

    /// Cells (at strength <=5, class rows) with estimated pairs.
    fn estimates(&self) -> Vec<String> {
        let titles = row_titles();
        let mut notes = Vec::new();
        for t in &self.methods {
            for (r, row) in t.cells.iter().enumerate().take(Class::ALL.len()) {
                let c = row[4];
                if c.estimated > 0 {
                    notes.push(format!(
                        "{}, {}: {} of {} pairs estimated",
                        t.method, titles[r], c.estimated, c.scored
                    ));
                }
            }
        }
        notes
    }

    /// Scored pairs whose `D` is an estimate, over every method.
    pub fn estimated_pairs(&self) -> usize {
        self.methods
            .iter()
            .map(|t| t.cells[Class::ALL.len()][4].estimated)
            .sum()
    }

    /// Markdown: Tables 1-5, then Table 6.
    pub fn to_markdown(&self) -> String {
        let titles = row_titles();
        let mut s = String::new();
        for (i, t) in self.methods.iter().enumerate() {
            let _ = writeln!(
                s,
                "Table {}. {}: mean geodesic error D per class, strength 1 to <=5.\n",
                i + 1,
                t.method
            );
            let _ = writeln!(s, "| | {} |", COLUMNS.join(" | "));
            let _ = writeln!(s, "|---|{}", "---|".repeat(5));
            for (r, row) in t.cells.iter().enumerate() {
                let cells: Vec<String> = row.iter().map(|c| c.text()).collect();
                let _ = writeln!(s, "| {} | {} |", titles[r], cells.join(" | "));
            }
            s.push('\n');
        }
        let n = self.methods.len();
        let _ = writeln!(s, "Table {}. Winning methods per class.\n", n + 1);
        let _ = writeln!(s, "| | 1 | <=3 | <=5 |\n|---|---|---|---|");
        for (r, w) in self.winners.iter().enumerate() {
            let _ = writeln!(s, "| {} | {} |", titles[r], w.join(" | "));
        }
        let notes = self.incomplete();
        if !notes.is_empty() {
            let _ = writeln!(
                s,
                "\n`*`: pairs missing, failed or timed out (at strength <=5):\n"
            );
            for n in notes {
                let _ = writeln!(s, "- {n}");
            }
        }
        let estimates = self.estimates();
        if !estimates.is_empty() {
            let _ = writeln!(
                s,
                "\n`~`: D estimated on a random sample of some pairs, whose exact measure would have passed its budget (at strength <=5; each record has its standard error):\n"
            );
            for n in estimates {
                let _ = writeln!(s, "- {n}");
            }
        }
        s
    }

    /// CSV: one line per cell
    /// (`table,method,row,column,mean,scored,expected,estimated`), then the
    /// winners (`6,winners,row,column,methods,,,`).
    pub fn to_csv(&self) -> String {
        let titles = row_titles();
        let mut s = String::from("table,method,row,column,mean,scored,expected,estimated\n");
        for (i, t) in self.methods.iter().enumerate() {
            for (r, row) in t.cells.iter().enumerate() {
                for (c, cell) in row.iter().enumerate() {
                    let mean = cell.mean.map(|m| format!("{m:.6}")).unwrap_or_default();
                    let _ = writeln!(
                        s,
                        "{},{},{},{},{},{},{},{}",
                        i + 1,
                        t.method,
                        titles[r],
                        COLUMNS[c],
                        mean,
                        cell.scored,
                        cell.expected,
                        cell.estimated
                    );
                }
            }
        }
        for (r, w) in self.winners.iter().enumerate() {
            for (c, col) in WINNER_COLUMNS.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "{},winners,{},{},\"{}\",,,",
                    self.methods.len() + 1,
                    titles[r],
                    COLUMNS[*col],
                    w[c]
                );
            }
        }
        s
    }

    /// LaTeX: one `table` environment per table.
    pub fn to_latex(&self) -> String {
        let titles = row_titles();
        let esc = |t: &str| t.replace('_', "\\_").replace('&', "\\&");
        let col = |c: &str| c.replace("<=", "$\\le$");
        let mut s = String::new();
        for t in &self.methods {
            let _ = writeln!(
                s,
                "\\begin{{table}}\n\\centering\n\\caption{{{}: mean geodesic error per class and strength.}}\n\\begin{{tabular}}{{lrrrrr}}\n\\hline",
                esc(&t.method)
            );
            let cols: Vec<String> = COLUMNS.iter().map(|c| col(c)).collect();
            let _ = writeln!(s, " & {} \\\\\n\\hline", cols.join(" & "));
            for (r, row) in t.cells.iter().enumerate() {
                if r == Class::ALL.len() {
                    s.push_str("\\hline\n");
                }
                let cells: Vec<String> = row.iter().map(|c| c.text()).collect();
                let _ = writeln!(s, "{} & {} \\\\", titles[r], cells.join(" & "));
            }
            s.push_str("\\hline\n\\end{tabular}\n\\end{table}\n\n");
        }
        let _ = writeln!(
            s,
            "\\begin{{table}}\n\\centering\n\\caption{{Winning methods per class.}}\n\\begin{{tabular}}{{llll}}\n\\hline\n & 1 & {} & {} \\\\\n\\hline",
            col("<=3"),
            col("<=5")
        );
        for (r, w) in self.winners.iter().enumerate() {
            let _ = writeln!(
                s,
                "{} & {} \\\\",
                titles[r],
                w.iter().map(|x| esc(x)).collect::<Vec<_>>().join(" & ")
            );
        }
        s.push_str("\\hline\n\\end{tabular}\n\\end{table}\n");
        s
    }
}
