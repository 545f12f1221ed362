//! The report (`runner report`) and `runner render-map`, on maps scored
//! with `runner score`: the page parses, everything it refers to resolves,
//! every run appears, its curves are the records' curves, and the colour
//! transfer of the ground truth gives each vertex its true colour.

#![allow(clippy::unwrap_used)]

mod common;

use base64::Engine as _;
use benchmark::tables::Record;
use common::{runner, stdout_of};
use mesh_core::{Correspondence, VertexId};
use std::collections::BTreeMap;
use std::path::Path;

fn scratch(name: &str) -> std::path::PathBuf {
    common::scratch("report", name)
}

/// A biped's dataset and maps for `runner score`: the ground truth of most
/// pairs; one pair all sent to one vertex, one unreadable, one sparse, one
/// absent.
fn scored(dir: &Path) -> std::path::PathBuf {
    let data = dir.join("data");
    common::creature_dataset(&data, &[("1", "biped")]);
    let maps = dir.join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    for entry in std::fs::read_dir(&data).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let Some(stem) = name.strip_suffix(".labels") else {
            continue;
        };
        if stem.contains(".null.") || stem == "0001.noise.5" {
            continue;
        }
        let labels = std::fs::read_to_string(&path).unwrap();
        let map = match stem {
            "0001.holes.2" => labels.lines().map(|_| "1\n").collect(),
            "0001.holes.3" => "not a map\n".to_string(),
            "0001.isometry.2" => labels
                .lines()
                .enumerate()
                .take(40)
                .map(|(k, x)| format!("{} {}\n", k + 1, x.trim()))
                .collect(),
            _ => labels,
        };
        std::fs::write(maps.join(format!("{stem}.map")), map).unwrap();
    }
    let out = dir.join("results");
    common::score(&data, &maps, "truth", &out);
    out
}

fn records(results: &Path) -> Vec<Record> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(results.join("records/truth")).unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        out.push(serde_json::from_str(&text).unwrap());
    }
    out
}

#[test]
fn the_report_parses_resolves_and_shows_every_run_with_its_curves() {
    let dir = scratch("page");
    let results = scored(&dir);
    let summary: serde_json::Value = serde_json::from_str(&stdout_of(
        &runner()
            .args(["report", "--results"])
            .arg(&results)
            .output()
            .unwrap(),
    ))
    .unwrap();
    let page = results.join("report.html");
    let text = std::fs::read_to_string(&page).unwrap();
    assert_eq!(summary["html_bytes"].as_u64().unwrap(), text.len() as u64);
    let doc = scraper::Html::parse_document(&text);
    assert!(doc.errors.is_empty(), "{:?}", doc.errors);
    // The parser does report what is wrong: a stray end tag.
    let broken = scraper::Html::parse_document("<!DOCTYPE html><p>a</div>");
    assert!(!broken.errors.is_empty());
    let select = |css: &str| scraper::Selector::parse(css).unwrap();

    // Every picture and link resolves: inline PNGs decode, files exist,
    // fragments name an element.
    let mut inline = 0;
    for img in doc.select(&select("img")) {
        let src = img.value().attr("src").unwrap();
        if let Some(data) = src.strip_prefix("data:image/png;base64,") {
            let png = base64::engine::general_purpose::STANDARD
                .decode(data)
                .unwrap();
            assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
            inline += 1;
        } else {
            assert!(results.join(src).is_file(), "{src}");
        }
    }
    let mut files = 0;
    for a in doc.select(&select("a[href]")) {
        let href = a.value().attr("href").unwrap();
        if let Some(id) = href.strip_prefix('#') {
            assert!(
                doc.select(&select(&format!("[id=\"{id}\"]")))
                    .next()
                    .is_some(),
                "{href}"
            );
        } else {
            assert!(results.join(href).is_file(), "{href}");
            files += 1;
        }
    }
    // The plot of every pair and one per class (the biped's nine), inline
    // and as files, beside the CSV.
    let plots = doc.select(&select("figure[data-curve] > svg")).count();
    assert_eq!(plots, 10);
    assert_eq!(
        std::fs::read_dir(results.join("curves")).unwrap().count(),
        10
    );

    // Every record appears, the scored ones with a picture.
    let records = records(&results);
    assert_eq!(records.len(), 44);
    let scored = records.iter().filter(|r| r.score.is_some()).count();
    assert_eq!(scored, 43, "holes.3 fails, the rest score");
    for r in &records {
        let css = format!("[data-run=\"truth/{}\"]", r.pair);
        assert_eq!(doc.select(&select(&css)).count(), 1, "{css}");
    }
    assert_eq!(inline, scored);
    assert_eq!(files, scored + 1 + 10, "pictures, curves.csv, the SVGs");
    let failures: Vec<String> = doc
        .select(&select("#failures tr[data-run]"))
        .map(|tr| tr.value().attr("data-run").unwrap().to_string())
        .collect();
    assert_eq!(
        failures,
        ["truth/0001.holes.3", "truth/0001.noise.5"],
        "the unreadable map failed, the absent one is missing"
    );
    let message = doc
        .select(&select("#failures tr[data-run=\"truth/0001.holes.3\"] td"))
        .next_back()
        .unwrap()
        .text()
        .collect::<String>();
    assert!(
        message.contains("0001.holes.3.map:1: expected a vertex id"),
        "{message}"
    );

    // The worst pair of a cell comes first.
    let holes: Vec<&str> = doc
        .select(&select("#maps-0-holes figure"))
        .map(|f| f.value().attr("data-run").unwrap())
        .collect();
    assert_eq!(holes[0], "truth/0001.holes.2");

    // curves.csv: each plot's points are the mean of its records' curves.
    let csv = std::fs::read_to_string(results.join("curves.csv")).unwrap();
    let mut points: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[1], "truth");
        points
            .entry(f[0].to_string())
            .or_default()
            .push(f[4].parse().unwrap());
    }
    assert_eq!(points.len(), 10);
    for (plot, got) in &points {
        let curves: Vec<&Vec<f64>> = records
            .iter()
            .filter(|r| plot == "all" || r.key().unwrap().class.file_name() == plot)
            .filter_map(|r| r.score.as_ref().map(|s| &s.curve))
            .collect();
        assert_eq!(got.len(), curves[0].len(), "{plot}");
        for (i, g) in got.iter().enumerate() {
            let want = curves.iter().map(|c| c[i]).sum::<f64>() / curves.len() as f64;
            assert!((g - want).abs() < 1e-12, "{plot} point {i}: {g} {want}");
        }
    }
    // The ground truth's curve reaches 1 at 0; the map to one vertex not.
    assert_eq!(points["isometry"][0], 1.0);
    assert!(points["holes"][0] < 0.9);
}

#[test]
fn the_colour_transfer_of_the_ground_truth_gives_each_vertex_its_true_colour() {
    let dir = scratch("transfer");
    common::creature_dataset(&dir, &[("1", "biped")]);
    let data = dataset::Dataset::open(&dir).unwrap();
    let null = data.null_mesh(1).unwrap();
    let colouring = report::colour::PositionColouring::of(&null);
    let mut checked = 0;
    for entry in data.pairs() {
        let pair = data.load(&entry.key).unwrap();
        let truth = Correspondence::dense(&pair.labels);
        let painting = report::colour::transfer(&colouring, &null, &pair.mesh, &truth);
        assert!(painting.balls.is_empty());
        assert_eq!(painting.vertices.len(), pair.mesh.n_vertices());
        for (y, colour) in painting.vertices.iter().enumerate() {
            let x = VertexId(pair.labels[y]);
            assert_eq!(
                *colour,
                colouring.at(null.position(x)),
                "{} {y}",
                entry.key.stem()
            );
            checked += 1;
        }
    }
    assert!(checked > 45 * 1000, "{checked}");
}

/// `runner render-map` of the quadruped's isometry 3 in `dir` with `map`
/// and the extra arguments `extra`, writing `out`.
fn render_map(dir: &Path, map: &str, extra: &[&str], out: &Path) -> std::process::Output {
    runner()
        .arg("render-map")
        .arg("--null")
        .arg(dir.join("0001.null.0.off"))
        .arg("--target")
        .arg(dir.join("0001.isometry.3.off"))
        .arg("--map")
        .arg(dir.join(map))
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn render_map_draws_a_pair_and_refuses_a_map_of_another_shape() {
    let dir = scratch("render-map");
    common::creature_dataset(&dir, &[("1", "quadruped")]);
    let png = dir.join("pair.png");
    let labels = dir.join("0001.isometry.3.labels");
    let labels = labels.to_str().unwrap();
    let json: serde_json::Value = serde_json::from_str(&stdout_of(&render_map(
        &dir,
        "0001.isometry.3.labels",
        &["--labels", labels, "--height", "100"],
        &png,
    )))
    .unwrap();
    assert_eq!(json["d"].as_f64().unwrap(), 0.0);
    assert_eq!(json["height"].as_u64().unwrap(), 100);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // Three panels of one creature side by side are wider than high.
    assert!(json["width"].as_u64().unwrap() > 200, "{json}");

    // The labels of a pair with fewer vertices do not map this target.
    let out = render_map(&dir, "0001.sampling.5.labels", &[], &dir.join("bad.png"));
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("sampling.5.labels"), "{err}");
    assert!(!dir.join("bad.png").exists());
}
