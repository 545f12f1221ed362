//! The page: plain HTML5 and CSS, no script; thumbnails inline as data
//! URLs, curves inline as SVG.

use crate::colour::{ErrorScale, scale_stops};
use crate::{Contents, RunPicture};
use base64::Engine as _;
use benchmark::Evaluation;
use benchmark::tables::{
    COLUMNS, Printed, Record, Status, Tables, WINNER_COLUMNS, WinnersOf, row_titles,
};
use dataset::Class;
use std::fmt::Write as _;

/// `s` with the characters HTML gives meaning to escaped.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// `s` as a path of a link: each segment percent-encoded where it is not
/// plain.
fn href(s: &str) -> String {
    let mut out = String::new();
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

const STYLE: &str = "
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1500px; color: #222; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
nav a { margin-right: 1.2em; }
table.t { border-collapse: collapse; margin: .6em 1.2em 1.2em 0; display: inline-table; vertical-align: top; }
table.t caption { text-align: left; font-weight: bold; padding-bottom: .3em; max-width: 28em; }
table.t td, table.t th { border: 1px solid #ccc; padding: .15em .5em; text-align: right; font-variant-numeric: tabular-nums; }
table.t th:first-child, table.t td:first-child { text-align: left; }
table.runs td { text-align: left; vertical-align: top; }
.curves { display: flex; flex-wrap: wrap; gap: .5em; }
.curves figure { margin: 0; }
.grid { display: flex; flex-wrap: wrap; gap: .4em; margin: .4em 0 1em; }
.grid figure { margin: 0; border: 1px solid #ddd; padding: 2px; background: #fff; }
.grid figcaption { font-size: .75em; text-align: center; }
.grid figure.bad { border-color: #c33; }
.grid figure:target { outline: 3px solid #2a6fd6; }
.legend { display: flex; align-items: center; gap: .8em; margin: .5em 0; }
details > summary { cursor: pointer; margin: .3em 0; }
.note { color: #666; font-size: .9em; }
";

/// The whole page.
pub(crate) fn page(c: &Contents<'_>) -> String {
    let mut s = String::with_capacity(1 << 20);
    let scored = c.records.iter().filter(|r| r.status == Status::Ok).count();
    let failed = c.records.len() - scored;
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>SHREC'10 correspondence report: {}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
        escape(&c.plan.data)
    );
    let _ = writeln!(
        s,
        "<h1>SHREC'10 correspondence report</h1>\n<p>Dataset <code>{}</code>: {} pairs \
         &times; {} methods ({}); {scored} runs scored, {failed} failed or timed out, {} \
         missing.</p>",
        escape(&c.plan.data),
        c.plan.pairs.len(),
        c.plan.methods.len(),
        escape(&c.plan.methods.join(", ")),
        c.missing.len(),
    );
    s.push_str(
        "<nav><a href=\"#tables\">Tables 1-6</a><a href=\"#curves\">Error curves</a>\
         <a href=\"#maps\">Maps</a><a href=\"#failures\">Failed and missing runs</a></nav>\n",
    );
    tables_section(&mut s, &c.tables);
    curves_section(&mut s, c);
    maps_section(&mut s, c);
    failures_section(&mut s, c);
    s.push_str("</body>\n</html>\n");
    s
}

fn tables_section(s: &mut String, tables: &[Tables]) {
    s.push_str("<section id=\"tables\">\n<h2>Tables 1-6</h2>\n");
    s.push_str(
        "<p class=\"note\">Each cell: the mean over the shapes and the strengths up to its \
         column. <code>*</code>: some pairs failed, timed out or are missing; <code>~</code>: \
         some pairs estimated on a sample.</p>\n",
    );
    for (i, t) in tables.iter().enumerate() {
        if i > 0 {
            let _ = writeln!(
                s,
                "<details><summary>The same in {}</summary>",
                escape(t.measure.title())
            );
        }
        measure_tables(s, t);
        if i > 0 {
            s.push_str("</details>\n");
        }
    }
    s.push_str("</section>\n");
}

fn measure_tables(s: &mut String, t: &Tables) {
    let titles = row_titles();
    let decimals = t.measure.decimals();
    let tag = t.measure.name();
    for part in t.printed() {
        match part {
            Printed::Method { number, table: m } => {
                let _ = write!(
                    s,
                    "<table class=\"t\" data-table=\"{tag}-{number}\"><caption>Table {number}. {}: {}</caption>\
                     <thead><tr><th></th>",
                    escape(&m.method),
                    escape(t.measure.title())
                );
                for col in COLUMNS {
                    let _ = write!(s, "<th>{}</th>", escape(col));
                }
                s.push_str("</tr></thead><tbody>");
                for (r, row) in m.cells.iter().enumerate() {
                    let _ = write!(s, "<tr><td>{}</td>", escape(titles[r]));
                    for cell in row {
                        let _ = write!(s, "<td>{}</td>", escape(&cell.text(decimals)));
                    }
                    s.push_str("</tr>");
                }
                s.push_str("</tbody></table>\n");
            }
            Printed::Winners { number, of, rows } => {
                let which = if of == WinnersOf::Paper {
                    "paper-winners"
                } else {
                    "winners"
                };
                let _ = write!(
                    s,
                    "<table class=\"t\" data-table=\"{tag}-{which}\"><caption>Table {number}. {}\
                     </caption><thead><tr><th></th>",
                    escape(of.caption())
                );
                for col in WINNER_COLUMNS {
                    let _ = write!(s, "<th>{}</th>", escape(COLUMNS[col]));
                }
                s.push_str("</tr></thead><tbody>");
                for (r, w) in rows.iter().enumerate() {
                    let _ = write!(s, "<tr><td>{}</td>", escape(titles[r]));
                    for name in w {
                        let _ = write!(s, "<td>{}</td>", escape(name));
                    }
                    s.push_str("</tr>");
                }
                s.push_str("</tbody></table>\n");
            }
        }
    }
}

fn curves_section(s: &mut String, c: &Contents<'_>) {
    s.push_str("<section id=\"curves\">\n<h2>Cumulative error curves</h2>\n");
    s.push_str(
        "<p class=\"note\">The fraction of points within a geodesic error (over \
         sqrt(area of the null)), averaged over the scored pairs (their number in the \
         legend); as files: <a href=\"curves.csv\">curves.csv</a>",
    );
    for (p, _) in &c.plots {
        let _ = write!(
            s,
            ", <a href=\"{}\">{}.svg</a>",
            href(&format!("curves/{}.svg", p.name)),
            escape(&p.name)
        );
    }
    s.push_str(".</p>\n<div class=\"curves\">\n");
    for (p, svg) in &c.plots {
        let _ = writeln!(
            s,
            "<figure data-curve=\"{}\">{}</figure>",
            escape(&p.name),
            svg_body(svg)
        );
    }
    s.push_str("</div>\n</section>\n");
}

/// An SVG document's `<svg>` element, without what precedes it (an XML
/// declaration cannot stand inside HTML).
fn svg_body(svg: &str) -> &str {
    svg.find("<svg").map_or(svg, |i| &svg[i..]).trim_end()
}

fn legend(s: &mut String) {
    let width = 300.0;
    s.push_str("<div class=\"legend\"><span>Error colours:</span><svg width=\"360\" height=\"34\" role=\"img\" aria-label=\"error colour scale\"><defs><linearGradient id=\"errscale\">");
    for &(t, c) in scale_stops() {
        let _ = write!(
            s,
            "<stop offset=\"{:.3}\" stop-color=\"rgb({},{},{})\"/>",
            t / ErrorScale::TOP,
            (c[0] * 255.0).round(),
            (c[1] * 255.0).round(),
            (c[2] * 255.0).round()
        );
    }
    let _ = write!(
        s,
        "</linearGradient></defs><rect x=\"10\" y=\"2\" width=\"{width}\" height=\"14\" fill=\"url(#errscale)\" stroke=\"#999\"/>"
    );
    for &(t, _) in scale_stops() {
        let x = 10.0 + width * t / ErrorScale::TOP;
        let label = if t >= ErrorScale::TOP {
            format!("&#8805;{t}")
        } else {
            format!("{t}")
        };
        let _ = write!(
            s,
            "<text x=\"{x:.1}\" y=\"30\" font-size=\"11\" text-anchor=\"middle\">{label}</text>"
        );
    }
    s.push_str(
        "</svg><span>geodesic error over sqrt(area of the null); grey: not read \
         (a sampled score), light grey: not mapped</span></div>\n",
    );
}

fn score_text(r: &Record) -> String {
    match &r.score {
        Some(sc) => {
            let mark = if matches!(sc.evaluation, Some(Evaluation::Estimated { .. })) {
                "~"
            } else {
                ""
            };
            format!("D {:.2}{mark} ({:.4})", sc.d, sc.d_normalized)
        }
        None => String::new(),
    }
}

fn maps_section(s: &mut String, c: &Contents<'_>) {
    s.push_str("<section id=\"maps\">\n<h2>Maps</h2>\n");
    s.push_str(
        "<p class=\"note\">Each picture: the null coloured by its position (each channel a \
         coordinate), the target coloured through the map (each point takes the colour of \
         its image on the null), the target coloured by each point's error. Sparse maps are \
         balls at the matched points. Pairs worst first; click a thumbnail for the full \
         picture with the null.</p>\n",
    );
    legend(s);
    if let Some(why) = c.no_pictures {
        let _ = writeln!(s, "<p>No pictures: {}</p>", escape(why));
    }
    for (mi, method) in c.plan.methods.iter().enumerate() {
        let _ = writeln!(s, "<h3 id=\"maps-{mi}\">{}</h3>", escape(method));
        for class in Class::ALL {
            let mut runs: Vec<&Record> = c
                .records
                .iter()
                .filter(|r| &r.method == method && r.status == Status::Ok)
                .filter(|r| r.key().map(|k| k.class) == Some(class))
                .collect();
            if runs.is_empty() {
                continue;
            }
            let d = |r: &Record| r.score.as_ref().map_or(f64::NAN, |sc| sc.d);
            runs.sort_by(|a, b| d(b).total_cmp(&d(a)).then_with(|| a.pair.cmp(&b.pair)));
            let mean = runs.iter().map(|r| d(r)).sum::<f64>() / runs.len() as f64;
            let _ = writeln!(
                s,
                "<details open id=\"maps-{mi}-{}\"><summary>{}: {} pairs, mean D {mean:.2}, worst {} ({:.2})</summary><div class=\"grid\">",
                class.file_name(),
                escape(class.title()),
                runs.len(),
                escape(&runs[0].pair),
                d(runs[0])
            );
            for r in runs {
                figure(s, c, r);
            }
            s.push_str("</div></details>\n");
        }
    }
    s.push_str("</section>\n");
}

fn figure(s: &mut String, c: &Contents<'_>, r: &Record) {
    let run = format!("{}/{}", r.method, r.pair);
    let bad = r.score.as_ref().is_some_and(|sc| sc.d_normalized > 0.1);
    let _ = write!(
        s,
        "<figure id=\"{}\" data-run=\"{}\"{}>",
        run_id(&r.method, &r.pair),
        escape(&run),
        if bad { " class=\"bad\"" } else { "" }
    );
    match c.pictures.get(&(r.method.clone(), r.pair.clone())) {
        Some(RunPicture::Drawn { thumb, full }) => {
            let data = base64::engine::general_purpose::STANDARD.encode(thumb);
            let _ = write!(
                s,
                "<a href=\"{}\"><img src=\"data:image/png;base64,{data}\" alt=\"{} on {}: colour transfer and error\"></a>",
                href(full),
                escape(&r.method),
                escape(&r.pair)
            );
        }
        Some(RunPicture::Absent(why)) => {
            let _ = write!(s, "<p class=\"note\">{}</p>", escape(why));
        }
        None => s.push_str("<p class=\"note\">not drawn</p>"),
    }
    let _ = writeln!(
        s,
        "<figcaption>{}<br>{}</figcaption></figure>",
        escape(&r.pair),
        escape(&score_text(r))
    );
}

/// The element id of a run's figure: `run-METHOD-PAIR`, characters other
/// than letters, digits, `-`, `_` and `.` as `_`.
pub(crate) fn run_id(method: &str, pair: &str) -> String {
    let clean = |t: &str| -> String {
        t.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    };
    format!("run-{}-{}", clean(method), clean(pair))
}

fn failures_section(s: &mut String, c: &Contents<'_>) {
    s.push_str("<section id=\"failures\">\n<h2>Failed, timed-out and missing runs</h2>\n");
    let bad: Vec<&Record> = c
        .records
        .iter()
        .filter(|r| r.status != Status::Ok)
        .collect();
    if bad.is_empty() && c.missing.is_empty() {
        s.push_str("<p>None: every run of the plan was scored.</p>\n</section>\n");
        return;
    }
    s.push_str(
        "<table class=\"t runs\"><thead><tr><th>method</th><th>pair</th><th>status</th>\
         <th>message</th></tr></thead><tbody>\n",
    );
    for r in bad {
        let status = match r.status {
            Status::Failed => "failed",
            Status::Timeout => "timed out",
            Status::Ok => "scored",
        };
        let _ = writeln!(
            s,
            "<tr data-run=\"{}\"><td>{}</td><td>{}</td><td>{status}</td><td>{}</td></tr>",
            escape(&format!("{}/{}", r.method, r.pair)),
            escape(&r.method),
            escape(&r.pair),
            escape(r.message.as_deref().unwrap_or(""))
        );
    }
    for (m, p, unreadable) in c.missing {
        let (status, why) = match unreadable {
            Some(e) => ("unreadable", format!("the record cannot be read: {e}")),
            None => (
                "missing",
                "no record: not run yet, or the sweep was interrupted".to_string(),
            ),
        };
        let _ = writeln!(
            s,
            "<tr data-run=\"{}\"><td>{}</td><td>{}</td><td>{status}</td><td>{}</td></tr>",
            escape(&format!("{m}/{p}")),
            escape(m),
            escape(p),
            escape(&why)
        );
    }
    s.push_str("</tbody></table>\n</section>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_leaves_no_markup() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        assert_eq!(
            href("pictures/a b/0001.x.1.png"),
            "pictures/a%20b/0001.x.1.png"
        );
    }

    #[test]
    fn an_xml_declaration_is_cut_from_inline_svg() {
        assert_eq!(
            svg_body("<?xml version=\"1.0\"?>\n<svg a=\"1\"></svg>\n"),
            "<svg a=\"1\"></svg>"
        );
    }
}
