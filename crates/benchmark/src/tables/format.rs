//! The tables written out: Markdown, CSV and LaTeX.

use super::*;

impl Tables {
    /// Markdown: Tables 1-5, then Table 6.
    pub fn to_markdown(&self) -> String {
        let titles = row_titles();
        let mut s = String::new();
        for part in self.printed() {
            match part {
                Printed::Method { number, table: t } => {
                    let _ = writeln!(
                        s,
                        "Table {number}. {}: {} per class, strength 1 to <=5.\n",
                        markdown_text(&t.method),
                        self.measure.title()
                    );
                    let _ = writeln!(s, "| | {} |", COLUMNS.join(" | "));
                    let _ = writeln!(s, "|---|{}", "---|".repeat(5));
                    for (r, row) in t.cells.iter().enumerate() {
                        let cells: Vec<String> = row
                            .iter()
                            .map(|c| c.text(self.measure.decimals()))
                            .collect();
                        let _ = writeln!(s, "| {} | {} |", titles[r], cells.join(" | "));
                    }
                    s.push('\n');
                }
                Printed::Winners { number, of, rows } => {
                    let _ = writeln!(s, "Table {number}. {}.\n", of.caption());
                    let _ = writeln!(s, "| | 1 | <=3 | <=5 |\n|---|---|---|---|");
                    for (r, w) in rows.iter().enumerate() {
                        let w: Vec<String> = w.iter().map(|x| markdown_text(x)).collect();
                        let _ = writeln!(s, "| {} | {} |", titles[r], w.join(" | "));
                    }
                    if of == WinnersOf::Paper {
                        s.push('\n');
                    }
                }
            }
        }
        let notes = self.incomplete();
        if !notes.is_empty() {
            let _ = writeln!(
                s,
                "\n`*`: pairs missing, failed or timed out (at strength <=5):\n"
            );
            for n in notes {
                let _ = writeln!(s, "- {}", markdown_text(&n));
            }
        }
        let estimates = self.estimates();
        if !estimates.is_empty() {
            let _ = writeln!(
                s,
                "\n`~`: D estimated on a random sample of some pairs, whose exact measure would have passed its budget (at strength <=5; each record has its standard error):\n"
            );
            for n in estimates {
                let _ = writeln!(s, "- {}", markdown_text(&n));
            }
        }
        if !self.programs.is_empty() {
            let programs: Vec<String> = self.programs.iter().map(|p| markdown_text(p)).collect();
            let _ = writeln!(s, "\nRecords made by {}.", programs.join("; "));
        }
        s
    }

    /// CSV: one line per cell (`table,method,row,column,mean,scored,expected,
    /// estimated,d_sqrt_area,d_diameter,auc_0.1,auc_0.25`, `mean` in the
    /// tables' measure), then the winners (`6,winners,row,column,methods`
    /// and empty fields).
    pub fn to_csv(&self) -> String {
        let titles = row_titles();
        let mut s = String::from(
            "table,method,row,column,mean,scored,expected,estimated,d_sqrt_area,d_diameter,auc_0.1,auc_0.25\n",
        );
        let num = |v: Option<f64>| v.map(|m| format!("{m:.6}")).unwrap_or_default();
        for part in self.printed() {
            match part {
                Printed::Method { number, table: t } => {
                    for (r, row) in t.cells.iter().enumerate() {
                        for (c, cell) in row.iter().enumerate() {
                            let _ = writeln!(
                                s,
                                "{number},{},{},{},{},{},{},{},{},{},{},{}",
                                csv_field(&t.method),
                                titles[r],
                                COLUMNS[c],
                                num(cell.mean),
                                cell.scored,
                                cell.expected,
                                cell.estimated,
                                num(cell.d_sqrt_area),
                                num(cell.d_diameter),
                                num(cell.auc_010),
                                num(cell.auc_025)
                            );
                        }
                    }
                }
                Printed::Winners { number, of, rows } => {
                    let label = if of == WinnersOf::Paper {
                        "paper-winners"
                    } else {
                        "winners"
                    };
                    for (r, w) in rows.iter().enumerate() {
                        for (c, col) in WINNER_COLUMNS.iter().enumerate() {
                            let _ = writeln!(
                                s,
                                "{number},{label},{},{},{},,,,,,,",
                                titles[r],
                                COLUMNS[*col],
                                csv_field_quoted(&w[c])
                            );
                        }
                    }
                }
            }
        }
        s
    }

    /// LaTeX: one `table` environment per table.
    pub fn to_latex(&self) -> String {
        let titles = row_titles();
        let esc = latex_text;
        let col = |c: &str| c.replace("<=", "$\\le$");
        let mut s = String::new();
        for part in self.printed() {
            match part {
                Printed::Method { table: t, .. } => {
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
                        let cells: Vec<String> = row
                            .iter()
                            .map(|c| c.text(self.measure.decimals()))
                            .collect();
                        let _ = writeln!(s, "{} & {} \\\\", titles[r], cells.join(" & "));
                    }
                    s.push_str("\\hline\n\\end{tabular}\n\\end{table}\n\n");
                }
                Printed::Winners { of, rows, .. } => {
                    let _ = writeln!(
                        s,
                        "\\begin{{table}}\n\\centering\n\\caption{{{}.}}\n\\begin{{tabular}}{{llll}}\n\\hline\n & 1 & {} & {} \\\\\n\\hline",
                        esc(of.caption()),
                        col("<=3"),
                        col("<=5")
                    );
                    for (r, w) in rows.iter().enumerate() {
                        let _ = writeln!(
                            s,
                            "{} & {} \\\\",
                            titles[r],
                            w.iter().map(|x| esc(x)).collect::<Vec<_>>().join(" & ")
                        );
                    }
                    s.push_str("\\hline\n\\end{tabular}\n\\end{table}\n");
                    if of == WinnersOf::Paper {
                        s.push('\n');
                    }
                }
            }
        }
        for p in &self.programs {
            let _ = writeln!(s, "% Records made by {}.", p.replace(['\n', '\r'], " "));
        }
        s
    }
}

/// `text` in a Markdown table's cell or list: the characters that would end
/// a cell or start markup escaped with a backslash, line breaks as spaces.
fn markdown_text(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '|' | '\\' | '*' | '`' | '<' | '>' | '[' | ']' => {
                out.push('\\');
                out.push(c);
            }
            '\n' | '\r' => out.push(' '),
            _ => out.push(c),
        }
    }
    out
}

/// `text` as one CSV field: quoted (inner quotes doubled) when it holds a
/// comma, a quote or a line break.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        csv_field_quoted(text)
    } else {
        text.to_string()
    }
}

/// `text` as one quoted CSV field.
fn csv_field_quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "\"\""))
}

/// `text` in LaTeX's running text: each of its ten special characters
/// written as itself, so no input can run a command (`\input{...}`).
fn latex_text(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            '\\' => out.push_str("\\textbackslash{}"),
            '\n' | '\r' => out.push(' '),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{csv_field, latex_text, markdown_text};

    #[test]
    fn embedded_text_cannot_escape_its_format() {
        assert_eq!(latex_text("fm_k80"), "fm\\_k80");
        assert_eq!(
            latex_text("\\input{/etc/passwd}"),
            "\\textbackslash{}input\\{/etc/passwd\\}"
        );
        assert_eq!(
            latex_text("a&b%c$d#e^f~g"),
            "a\\&b\\%c\\$d\\#e\\textasciicircum{}f\\textasciitilde{}g"
        );
        assert_eq!(markdown_text("a|b"), "a\\|b");
        assert_eq!(markdown_text("<script>"), "\\<script\\>");
        assert_eq!(csv_field("sm1"), "sm1");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
