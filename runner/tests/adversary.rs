//! The benchmark tried as an adversary would (issue 53): names that would
//! escape their directory, scores that could be gamed, inputs that would
//! make a message or a record huge, and small inconsistencies of messages.
//! Stops and time-outs are in `runner/tests/stops.rs`.

#![allow(clippy::unwrap_used)]

mod common;

use common::{record, runner, stdout_of};
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

fn scratch(name: &str) -> PathBuf {
    common::scratch("adversary", name)
}

/// One quadruped's dataset at 2000 vertices, made once for the file's tests.
fn dataset() -> &'static Path {
    static DATA: OnceLock<PathBuf> = OnceLock::new();
    DATA.get_or_init(|| {
        let dir = scratch("data");
        common::creature_dataset(&dir, &[("1", "quadruped")]);
        dir
    })
}

/// Every file under `dir`, as paths relative to it.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().filter_map(|e| e.ok()) {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

fn score_with(maps: &Path, name: &str, out: &Path, extra: &[&str]) -> Output {
    runner()
        .args(["score", "--quiet", "--name", name, "--data"])
        .arg(dataset())
        .arg("--maps")
        .arg(maps)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// A directory of maps: the ground truth of `pairs` (their labels).
fn truth_maps(dir: &Path, pairs: &[&str]) -> PathBuf {
    let maps = dir.join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    for pair in pairs {
        std::fs::copy(
            dataset().join(format!("{pair}.labels")),
            maps.join(format!("{pair}.map")),
        )
        .unwrap();
    }
    maps
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}

#[test]
fn score_names_are_checked_before_anything_is_written() {
    let dir = scratch("names");
    let root = dir.join("a/b");
    std::fs::create_dir_all(&root).unwrap();
    let maps = truth_maps(&root, &["0001.isometry.1"]);
    let before = files_under(&dir);
    let long = "a".repeat(65);
    for (name, says) in [
        ("../../escape", "`/`"),
        ("/abs/path", "`/`"),
        ("", "cannot be empty"),
        (".hidden", "cannot start with `.`"),
        ("tab\\input{x}", "`\\\\`"),
        ("x\u{1b}[31m", "`\\u{1b}`"),
        (long.as_str(), "at most 64 characters, this one has 65"),
    ] {
        let out = score_with(&maps, name, &root.join("out"), &[]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{name:?}: {err}");
        assert!(err.contains(says), "{name:?}: {err}");
        assert!(
            !err.contains('\u{1b}'),
            "{name:?}: an escape reached the terminal"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    assert_eq!(files_under(&dir), before, "a refused name wrote files");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn score_into_a_sweeps_directory_keeps_its_records_unless_forced() {
    let dir = scratch("over-sweep");
    let out = dir.join("results");
    let sweep = common::runner()
        .args(["--quiet", "--methods", "x-fail", "--classes", "isometry"])
        .args(["--strengths", "1", "--data"])
        .arg(dataset())
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    stdout_of(&sweep);
    let swept = std::fs::read(out.join("records/x-fail/0001.isometry.1.json")).unwrap();
    let maps = truth_maps(&dir, &["0001.isometry.1"]);
    // The sweep's own name: refused, nothing touched.
    let refused = score_with(&maps, "x-fail", &out, &[]);
    let err = stderr(&refused);
    assert_eq!(refused.status.code(), Some(2), "{err}");
    assert!(
        err.contains("made by a sweep") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(out.join("records/x-fail/0001.isometry.1.json")).unwrap(),
        swept
    );
    // Another case of it: refused too (one folder on some file systems).
    let refused = score_with(&maps, "X-FAIL", &out, &[]);
    assert_eq!(refused.status.code(), Some(2), "{}", stderr(&refused));
    assert!(
        stderr(&refused).contains("only in case"),
        "{}",
        stderr(&refused)
    );
    // A new name joins the sweep's plan, which keeps its method.
    stdout_of(&score_with(&maps, "mine", &out, &[]));
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(plan["methods"], serde_json::json!(["x-fail", "mine"]));
    // Scoring the same maps again under that name is no conflict.
    stdout_of(&score_with(&maps, "mine", &out, &[]));
    // --force replaces the sweep's records.
    stdout_of(&score_with(&maps, "x-fail", &out, &["--force"]));
    assert_eq!(record(&out, "x-fail", "0001.isometry.1")["status"], "ok");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn names_read_back_from_a_results_directory_cannot_escape_it() {
    let dir = scratch("read-back");
    let results = dir.join("a/b/results");
    let maps = truth_maps(&dir, &["0001.isometry.1"]);
    stdout_of(&score_with(&maps, "good", &results, &[]));
    // The directory rewritten as an adversary would: the method renamed
    // `../../evil` in the plan and the record, its files where that name
    // points.
    let evil = "../../evil";
    let plan = std::fs::read_to_string(results.join("sweep.json"))
        .unwrap()
        .replace("\"good\"", &format!("\"{evil}\""));
    std::fs::write(results.join("sweep.json"), plan).unwrap();
    for part in ["records", "maps", "errors"] {
        let from = results.join(part).join("good");
        let to = results.join(part).join(evil);
        std::fs::create_dir_all(&to).unwrap();
        for e in std::fs::read_dir(&from).unwrap() {
            let e = e.unwrap();
            let text = std::fs::read_to_string(e.path())
                .unwrap()
                .replace("\"good\"", &format!("\"{evil}\""));
            std::fs::write(to.join(e.file_name()), text).unwrap();
        }
    }
    let before = files_under(&dir);
    let report = runner()
        .args(["report", "--results"])
        .arg(&results)
        .arg("--out")
        .arg(results.join("report.html"))
        .output()
        .unwrap();
    let err = stderr(&report);
    assert_eq!(report.status.code(), Some(2), "{err}");
    assert!(err.contains("sweep.json") && err.contains("`/`"), "{err}");
    let merged = dir.join("a/b/merged");
    let tables = runner()
        .args(["tables", "--results"])
        .arg(&results)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    let err = stderr(&tables);
    assert_eq!(tables.status.code(), Some(2), "{err}");
    assert!(err.contains("sweep.json"), "{err}");
    let after: Vec<PathBuf> = files_under(&dir)
        .into_iter()
        .filter(|p| !p.starts_with("a/b/merged"))
        .collect();
    assert_eq!(after, before, "files written outside the results");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sparse_map_holds_each_point_of_y_once() {
    let dir = scratch("sparse");
    let maps = dir.join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    // One true pair, then a hundred copies of another: the copies would
    // outvote the true pair's error.
    let labels = std::fs::read_to_string(dataset().join("0001.isometry.1.labels")).unwrap();
    let truth_of_1: u32 = labels.lines().next().unwrap().trim().parse().unwrap();
    let wrong = if truth_of_1 == 3 { 4 } else { 3 };
    std::fs::write(maps.join("0001.isometry.1.map"), format!("2 {wrong}\n")).unwrap();
    let alone = dir.join("alone");
    stdout_of(&score_with(&maps, "m", &alone, &[]));
    let d_alone = record(&alone, "m", "0001.isometry.1")["score"]["d"]
        .as_f64()
        .unwrap();
    let gamed = format!("2 {wrong}\n{}", format!("1 {truth_of_1}\n").repeat(100));
    std::fs::write(maps.join("0001.isometry.1.map"), gamed).unwrap();
    let out = dir.join("gamed");
    stdout_of(&score_with(&maps, "m", &out, &[]));
    let r = record(&out, "m", "0001.isometry.1");
    assert_eq!(r["status"], "failed", "{r}");
    let msg = r["message"].as_str().unwrap();
    assert!(
        msg.contains("0001.isometry.1.map:3:")
            && msg.contains("first on line 2")
            && msg.contains("at most once"),
        "{msg}"
    );
    assert!(d_alone > 0.0, "{d_alone}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_map_with_a_huge_token_makes_a_small_record() {
    let dir = scratch("huge-token");
    let maps = dir.join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    let mut text = String::from("1\n2\n");
    text.push_str(&"9".repeat(100_000_000));
    text.push('\n');
    std::fs::write(maps.join("0001.isometry.1.map"), text).unwrap();
    let out = dir.join("out");
    stdout_of(&score_with(&maps, "m", &out, &[]));
    let path = out.join("records/m/0001.isometry.1.json");
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(size < 10_000, "a record of {size} bytes");
    let msg = record(&out, "m", "0001.isometry.1")["message"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        msg.contains(":3:") && msg.contains("(100000000 bytes)"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_labels_file_with_old_mac_line_ends_gives_a_short_message() {
    let dir = scratch("cr-labels");
    let data = dir.join("data");
    std::fs::create_dir_all(&data).unwrap();
    for e in std::fs::read_dir(dataset()).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), data.join(e.file_name())).unwrap();
    }
    let labels = data.join("0001.noise.1.labels");
    let cr = std::fs::read_to_string(&labels)
        .unwrap()
        .replace('\n', "\r");
    std::fs::write(&labels, cr).unwrap();
    let out = runner()
        .args(["evaluate", "--pair", "0001.noise.1", "--data"])
        .arg(&data)
        .arg("--map")
        .arg(&labels)
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.len() < 1000, "a message of {} bytes", err.len());
    assert!(
        !err.contains('\r'),
        "a raw carriage return reached the terminal"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_resume_says_which_records_it_cannot_read_and_edited_scores_are_not_tabulated() {
    let dir = scratch("resume-garbage");
    let maps = truth_maps(&dir, &["0001.isometry.1", "0001.isometry.2"]);
    let out = dir.join("out");
    stdout_of(&score_with(&maps, "m", &out, &[]));
    // One record hand-edited to an impossible score, one truncated.
    let edited = out.join("records/m/0001.isometry.1.json");
    let text = std::fs::read_to_string(&edited).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["score"]["d"] = serde_json::json!(1e308);
    std::fs::write(&edited, serde_json::to_string(&value).unwrap()).unwrap();
    let tables = runner()
        .args(["tables", "--results"])
        .arg(&out)
        .output()
        .unwrap();
    let said = stdout_of(&tables) + &stderr(&tables);
    assert!(
        said.contains("1 record files cannot be read") && said.contains("d = 1e308"),
        "{said}"
    );
    let truncated = out.join("records/m/0001.isometry.2.json");
    let text = std::fs::read_to_string(&truncated).unwrap();
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    // A sweep resumed over them names them before running them again.
    let sweep = runner()
        .args(["--quiet", "--methods", "x-fail", "--classes", "isometry"])
        .args(["--strengths", "1", "--resume", "--data"])
        .arg(dataset())
        .arg("--out")
        .arg(dir.join("sweep"))
        .output()
        .unwrap();
    stdout_of(&sweep);
    let rec = dir.join("sweep/records/x-fail/0001.isometry.1.json");
    std::fs::write(&rec, "{ garbage").unwrap();
    let again = runner()
        .args(["--quiet", "--methods", "x-fail", "--classes", "isometry"])
        .args(["--strengths", "1", "--resume", "--data"])
        .arg(dataset())
        .arg("--out")
        .arg(dir.join("sweep"))
        .output()
        .unwrap();
    let err = stderr(&again);
    assert!(again.status.success(), "{err}");
    assert!(
        err.contains("1 record files cannot be read and are run again")
            && err.contains("0001.isometry.1.json"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_methods_file_refuses_a_builtin_name_in_another_case_and_two_names_alike() {
    let dir = scratch("case");
    let cases = [
        (
            "[[method]]\nname = \"SM1\"\nbuiltin = \"sm1\"\n",
            "the name of a built-in method (`sm1`)",
        ),
        (
            "[[method]]\nname = \"Mine\"\nbuiltin = \"fm\"\n[[method]]\nname = \"mine\"\nbuiltin = \"fm\"\n",
            "only in case",
        ),
        (
            &format!(
                "[[method]]\nname = \"{}\"\nbuiltin = \"fm\"\n",
                "m".repeat(70)
            ),
            "at most 64 characters",
        ),
    ];
    for (text, says) in cases {
        let file = dir.join("m.toml");
        std::fs::write(&file, text).unwrap();
        let out = runner()
            .args(["--quiet", "--methods-file"])
            .arg(&file)
            .arg("--data")
            .arg(dataset())
            .arg("--out")
            .arg(dir.join("out"))
            .output()
            .unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
