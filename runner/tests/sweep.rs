//! The sweep end to end on a small dataset: every output written, a failing
//! and a panicking method recorded without stopping the sweep, an interrupted
//! sweep resumed to the same tables, the same tables from the same data run
//! one pair at a time.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use std::path::{Path, PathBuf};

mod common;

use common::{runner, stdout_of as summary};

fn scratch(name: &str) -> PathBuf {
    common::scratch("sweep", name)
}

/// Two small creatures' datasets in `dir`.
fn small_dataset(dir: &Path) {
    common::creature_dataset(dir, &[("1", "biped"), ("2", "quadruped")]);
}

fn sweep(data: &Path, out: &Path, methods: &str, extra: &[&str]) -> std::process::Output {
    common::small_sweep(data, out, methods)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn a_small_sweep_records_failures_resumes_and_repeats() {
    let dir = scratch("small");
    let data = dir.join("data");
    small_dataset(&data);
    // An uninterrupted sweep with a failing and a panicking method.
    let full = dir.join("full");
    let s = summary(&sweep(&data, &full, "sm1,x-fail,x-panic", &[]));
    assert!(
        s.contains("12 pairs x 3 methods: 12 scored, 24 failed, 0 timed out"),
        "{s}"
    );
    for f in [
        "sweep.json",
        "tables.md",
        "tables.csv",
        "tables.json",
        "tables.tex",
    ] {
        assert!(full.join(f).is_file(), "{f}");
    }
    let records = |m: &str| {
        std::fs::read_dir(full.join("records").join(m))
            .unwrap()
            .count()
    };
    assert_eq!(
        (records("sm1"), records("x-fail"), records("x-panic")),
        (12, 12, 12)
    );
    let rec: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(full.join("records/x-panic/0001.noise.2.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(rec["status"], "failed");
    assert!(
        rec["message"]
            .as_str()
            .unwrap()
            .contains("panicked: x-panic panics on purpose")
    );
    let tables = std::fs::read_to_string(full.join("tables.md")).unwrap();
    assert!(
        tables.contains("Table 2. Winning methods per class among the paper's methods")
            && tables.contains("Table 3. x-fail")
            && tables.contains("| Isometry | - | - |"),
        "{tables}"
    );
    assert!(
        tables.contains("x-fail, Isometry: 0 of 4 pairs scored"),
        "{tables}"
    );
    // --strict turns failures into exit code 1.
    let out = sweep(
        &data,
        &dir.join("strict"),
        "x-fail",
        &["--strict", "--shapes", "1"],
    );
    assert_eq!(out.status.code(), Some(1));

    // Interrupted: killed once a few records exist, then resumed.
    let cut = dir.join("cut");
    let mut child = common::small_sweep(&data, &cut, "sm1,x-fail,x-panic")
        .spawn()
        .unwrap();
    let sm1 = cut.join("records/sm1");
    let t = std::time::Instant::now();
    while std::fs::read_dir(&sm1).map_or(0, |d| d.count()) < 3 && t.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    let partial = std::fs::read_dir(&sm1).map_or(0, |d| d.count());
    assert!(partial < 12, "the sweep finished before it was interrupted");
    let out = sweep(&data, &cut, "sm1,x-fail,x-panic", &["--resume"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let resumed = std::fs::read_to_string(cut.join("tables.md")).unwrap();
    assert_eq!(resumed, tables, "resumed tables differ");
    // Resuming a finished sweep runs nothing and rewrites the same tables.
    let out = sweep(&data, &cut, "sm1,x-fail,x-panic", &["--resume"]);
    assert!(out.status.success());
    assert_eq!(
        std::fs::read_to_string(cut.join("tables.md")).unwrap(),
        tables
    );
    // runner tables rebuilds them from the records.
    let out = runner()
        .args(["tables", "--results"])
        .arg(&cut)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains(&tables[..200]));
    // ... and prints them in another reading, leaving the files in D.
    for (measure, title) in [
        (
            "auc",
            "sm1: mean area under the cumulative error curve up to 0.25",
        ),
        ("d_sqrt_area", "sm1: mean D / sqrt(area of X) per class"),
        (
            "d_diameter",
            "sm1: mean D / geodesic diameter of X per class",
        ),
    ] {
        let out = runner()
            .args(["tables", "--measure", measure, "--results"])
            .arg(&cut)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(out.status.success() && text.contains(title), "{text}");
        // Every reading of these is a fraction: the Isometry row's first
        // cell in 0..=1.
        let first = text
            .lines()
            .find_map(|l| l.strip_prefix("| Isometry | "))
            .and_then(|rest| rest.split(" |").next())
            .and_then(|cell| cell.parse::<f64>().ok());
        assert!(first.is_some_and(|v| (0.0..=1.0).contains(&v)), "{text}");
    }
    assert_eq!(
        std::fs::read_to_string(cut.join("tables.md")).unwrap(),
        tables
    );
    let record: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(cut.join("records/sm1/0001.isometry.1.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(record["score"]["evaluation"]["kind"], "exact");
    assert_eq!(record["score"]["geodesics"], "fmm");
    assert_eq!(record["score"]["curve"].as_array().unwrap().len(), 51);
    assert!(record["score"]["auc_025"].as_f64().unwrap() > 0.0);

    // Same data, one pair at a time instead of two: byte-identical tables.
    let again = dir.join("again");
    let out = sweep(
        &data,
        &again,
        "sm1,x-fail,x-panic",
        &["--pairs-at-once", "1"],
    );
    assert!(out.status.success());
    for f in ["tables.md", "tables.csv", "tables.json", "tables.tex"] {
        assert_eq!(
            std::fs::read(again.join(f)).unwrap(),
            std::fs::read(full.join(f)).unwrap(),
            "{f}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn time_outs_are_recorded_and_bad_selections_refused() {
    let dir = scratch("timeout");
    let data = dir.join("data");
    small_dataset(&data);
    let out = sweep(
        &data,
        &dir.join("t"),
        "sm1",
        &["--pair-timeout", "0.000001", "--shapes", "2"],
    );
    let s = summary(&out);
    assert!(
        s.contains("6 pairs x 1 methods: 0 scored, 0 failed, 6 timed out"),
        "{s}"
    );
    let rec: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("t/records/sm1/0002.isometry.1.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(rec["status"], "timeout");
    // No pair selected, an unknown method: one-line errors, exit code 2.
    for (args, msg) in [
        (vec!["--shapes", "9"], "no pair matches"),
        (vec!["--methods", "zz"], "unknown method `zz`"),
    ] {
        let mut cmd = runner();
        cmd.arg("--quiet")
            .arg("--data")
            .arg(&data)
            .arg("--out")
            .arg(dir.join("e"));
        if args[0] == "--shapes" {
            cmd.args(["--methods", "sm1"]);
        }
        let out = cmd.args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(
            err.contains(msg) && err.trim_end().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_null_that_cannot_be_evaluated_fails_its_runs_only() {
    let dir = scratch("badnull");
    let data = dir.join("data");
    small_dataset(&data);
    // A symmetry file of the wrong length for shape 2.
    std::fs::write(data.join("0002.null.0.sym"), "1\n2\n").unwrap();
    let s = summary(&sweep(&data, &dir.join("r"), "sm1", &[]));
    assert!(
        s.contains("12 pairs x 1 methods: 6 scored, 6 failed, 0 timed out"),
        "{s}"
    );
    let rec: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("r/records/sm1/0002.noise.1.json")).unwrap(),
    )
    .unwrap();
    let msg = rec["message"].as_str().unwrap();
    assert!(
        msg.contains("0002.null.0.sym") && msg.contains("2 entries"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
