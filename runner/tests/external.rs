//! Methods from outside the runner: external programs (the shell fixtures of
//! `fixtures/external`), variants of built-in methods from a methods file,
//! and directories of maps scored with `runner score`.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;

use common::{external_fixture, record, runner, stdout_of};

fn scratch(name: &str) -> PathBuf {
    common::scratch("external", name)
}

/// A methods file's entry running the fixture `script` as a dense external
/// method, with `extra` lines.
fn external_entry(name: &str, script: &str, extra: &str) -> String {
    format!(
        "[[method]]\nname = \"{name}\"\ncommand = [\"sh\", \"{}\", \"{{null}}\", \"{{target}}\", \"{{out}}\"]\ndensity = \"dense\"\n{extra}\n",
        external_fixture(script)
    )
}

/// Run the identity fixture by hand on `pair` of `data`, writing its map to
/// `out`.
fn identity_map(data: &Path, pair: &str, out: &Path) {
    let mesh = |stem: &str| data.join(format!("{stem}.off"));
    let made = Command::new("sh")
        .arg(external_fixture("identity.sh"))
        .arg(mesh("0001.null.0"))
        .arg(mesh(pair))
        .arg(out)
        .status()
        .unwrap();
    assert!(made.success());
}

/// One small creature's dataset in `dir`.
fn small_dataset(dir: &Path) {
    common::creature_dataset(dir, &[("1", "quadruped")]);
}

/// Whether process `pid` runs (a killed process that its new parent has not
/// reaped yet is a zombie, and does not).
fn running(pid: &str) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|stat| {
        let state = stat.rsplit(')').next().unwrap_or("").trim_start();
        !state.starts_with('Z') && !state.starts_with('X')
    })
}

/// A methods file with one external method per fixture.
fn methods_file(dir: &Path) -> PathBuf {
    let calls = dir.join("calls.txt");
    let pids = dir.join("pids.txt");
    let text = [
        external_entry(
            "identity",
            "identity.sh",
            &format!("env = {{ CALLS = \"{}\" }}", calls.display()),
        ),
        external_entry("failing", "fail.sh", ""),
        external_entry(
            "hanging",
            "hang.sh",
            &format!("timeout = 1\nenv = {{ PIDFILE = \"{}\" }}", pids.display()),
        ),
        external_entry("garbage", "garbage.sh", ""),
        external_entry("short", "short.sh", ""),
    ]
    .concat();
    let path = dir.join("methods.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(data: &Path, out: &Path, file: &Path, extra: &[&str]) -> Output {
    runner()
        .args([
            "--quiet",
            "--methods",
            "sm1",
            "--classes",
            "isometry,noise",
            "--strengths",
            "1,2",
        ])
        .arg("--data")
        .arg(data)
        .arg("--out")
        .arg(out)
        .arg("--methods-file")
        .arg(file)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn external_methods_are_scored_and_their_failures_recorded() {
    let dir = scratch("sweep");
    let data = dir.join("data");
    small_dataset(&data);
    let file = methods_file(&dir);
    let out = dir.join("out");
    let s = stdout_of(&sweep(&data, &out, &file, &[]));
    assert!(
        s.contains("4 pairs x 6 methods: 8 scored, 12 failed, 4 timed out"),
        "{s}"
    );
    let pair = "0001.isometry.1";
    // The correct map scores as `runner evaluate` scores the same map.
    let rec = record(&out, "identity", pair);
    assert_eq!(rec["status"], "ok");
    let map = dir.join("identity.map");
    identity_map(&data, pair, &map);
    let evaluated: serde_json::Value = serde_json::from_str(&stdout_of(
        &runner()
            .args(["evaluate", "--pair", pair, "--data"])
            .arg(&data)
            .arg("--map")
            .arg(&map)
            .output()
            .unwrap(),
    ))
    .unwrap();
    let d = rec["score"]["d"].as_f64().unwrap();
    assert_eq!(d, evaluated["score"]["d"].as_f64().unwrap());
    assert!(rec["diagnostics"].to_string().contains("process_seconds"));
    // Each failure recorded with what happened; the built-in method intact.
    let message = |m: &str| {
        record(&out, m, pair)["message"]
            .as_str()
            .unwrap()
            .to_string()
    };
    let failing = message("failing");
    assert!(
        failing.contains("exited with code 1")
            && failing.contains("stderr: loading ")
            && failing.ends_with("ValueError: the method broke on purpose"),
        "{failing}"
    );
    let hanging = record(&out, "hanging", pair);
    assert_eq!(hanging["status"], "timeout");
    assert!(
        hanging["message"]
            .as_str()
            .unwrap()
            .contains("no answer within 1.0 s")
    );
    // Killed at its time-out, well before its 300 s sleep ends.
    assert!(hanging["seconds"].as_f64().unwrap() < 60.0);
    let garbage = message("garbage");
    assert!(
        garbage.contains("without a usable map: line 1 of the map") && garbage.contains("`hello`"),
        "{garbage}"
    );
    let short = message("short");
    assert!(
        short.contains("10 points for the 3842 vertices of Y"),
        "{short}"
    );
    for p in [
        "0001.isometry.1",
        "0001.isometry.2",
        "0001.noise.1",
        "0001.noise.2",
    ] {
        assert_eq!(record(&out, "sm1", p)["status"], "ok", "{p}");
    }
    // The hanging script's background child went with its process group.
    let pids = std::fs::read_to_string(dir.join("pids.txt")).unwrap();
    assert_eq!(pids.lines().count(), 4);
    for pid in pids.lines() {
        assert!(
            !running(pid.trim()),
            "process {pid} outlived its method's time-out"
        );
    }
    // The external methods are in the tables beside the built-in one.
    let tables = std::fs::read_to_string(out.join("tables.md")).unwrap();
    for m in ["sm1", "identity", "failing", "hanging", "garbage", "short"] {
        assert!(tables.contains(&format!(". {m}:")), "{m}: {tables}");
    }
    // --resume runs none of the recorded external runs again.
    let calls = || {
        std::fs::read_to_string(dir.join("calls.txt"))
            .unwrap()
            .lines()
            .count()
    };
    assert_eq!(calls(), 4);
    let again = stdout_of(&sweep(&data, &out, &file, &["--resume"]));
    assert!(
        again.contains("8 scored, 12 failed, 4 timed out"),
        "{again}"
    );
    assert_eq!(calls(), 4);
    assert_eq!(
        std::fs::read_to_string(out.join("tables.md")).unwrap(),
        tables
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn meshes_are_given_in_the_format_asked_for() {
    let dir = scratch("formats");
    let data = dir.join("data");
    small_dataset(&data);
    let file = dir.join("formats.toml");
    let text: String = ["off", "obj", "ply"]
        .iter()
        .map(|f| {
            external_entry(
                &format!("id-{f}"),
                "identity.sh",
                &format!("format = \"{f}\""),
            )
        })
        .collect();
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let s = stdout_of(&sweep(&data, &out, &file, &[]));
    assert!(s.contains("4 pairs x 4 methods: 16 scored"), "{s}");
    // The same map from each format: the same D.
    for pair in ["0001.isometry.1", "0001.noise.2"] {
        let d = |m: &str| record(&out, m, pair)["score"]["d"].as_f64().unwrap();
        assert_eq!(d("id-off"), d("id-obj"), "{pair}");
        assert_eq!(d("id-off"), d("id-ply"), "{pair}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn variants_are_built_and_refused_before_the_sweep() {
    let dir = scratch("variants");
    let data = dir.join("data");
    small_dataset(&data);
    let file = dir.join("variants.toml");
    std::fs::write(
        &file,
        "[[method]]\nname = \"sm1-k4\"\nbuiltin = \"sm1\"\nparams = { k = 4 }\n",
    )
    .unwrap();
    let out = dir.join("out");
    let s = stdout_of(&sweep(&data, &out, &file, &[]));
    assert!(s.contains("4 pairs x 2 methods: 8 scored"), "{s}");
    let base = record(&out, "sm1", "0001.noise.1");
    let variant = record(&out, "sm1-k4", "0001.noise.1");
    assert_eq!(variant["method"], "sm1-k4");
    // Another embedding dimension: another registration.
    assert_ne!(base["diagnostics"], variant["diagnostics"]);
    // Its provenance: the parameters given over every default.
    let params = spectral_matching::SmParams {
        k: 4,
        ..Default::default()
    };
    assert_eq!(
        variant["provenance"]["method"],
        format!("sm1 {params:?}"),
        "{variant}"
    );
    // An unknown parameter: refused in one line naming the file, the method
    // and the field, before anything is written.
    std::fs::write(
        &file,
        "[[method]]\nname = \"sm1-bad\"\nbuiltin = \"sm1\"\nparams = { kk = 4 }\n",
    )
    .unwrap();
    let refused = dir.join("refused");
    let r = sweep(&data, &refused, &file, &[]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr).to_string();
    assert!(
        err.trim_end().lines().count() == 1
            && err.contains(&file.display().to_string())
            && err.contains("method `sm1-bad`")
            && err.contains("params.kk: unknown field `kk`"),
        "{err}"
    );
    assert!(
        !refused.exists(),
        "a refused sweep wrote its output directory"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn maps_made_elsewhere_are_scored_and_missing_ones_counted() {
    let dir = scratch("score");
    let data = dir.join("data");
    small_dataset(&data);
    let maps = dir.join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    // Two good maps in two formats, one malformed, one for no pair.
    for pair in ["0001.isometry.1", "0001.noise.3"] {
        identity_map(&data, pair, &maps.join(format!("{pair}.map")));
    }
    let labels = std::fs::read_to_string(data.join("0001.holes.2.labels")).unwrap();
    std::fs::write(maps.join("0001.holes.2.map"), &labels).unwrap();
    std::fs::write(maps.join("0001.sampling.1.map"), "1\n2\nthree\n").unwrap();
    std::fs::write(maps.join("0009.isometry.1.map"), "1\n").unwrap();
    let out = dir.join("scored");
    let s = common::score(&data, &maps, "mine", &out);
    assert!(
        s.contains("45 pairs: 3 scored, 1 failed, 41 missing") && s.contains("(1 files in"),
        "{s}"
    );
    // The ground truth itself scores zero.
    let truth = record(&out, "mine", "0001.holes.2");
    assert_eq!(truth["score"]["d"].as_f64(), Some(0.0));
    let bad = record(&out, "mine", "0001.sampling.1");
    let msg = bad["message"].as_str().unwrap();
    assert!(
        msg.contains("0001.sampling.1.map:3:") && msg.contains("`three`"),
        "{msg}"
    );
    let tables = std::fs::read_to_string(out.join("tables.md")).unwrap();
    assert!(tables.contains("Table 1. mine"), "{tables}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn match_runs_a_method_of_the_methods_file() {
    let dir = scratch("match");
    let data = dir.join("data");
    small_dataset(&data);
    let file = methods_file(&dir);
    let map = dir.join("m.txt");
    let out = runner()
        .args(["match", "--method", "identity", "--methods-file"])
        .arg(&file)
        .arg(data.join("0001.null.0.off"))
        .arg(data.join("0001.isometry.1.off"))
        .arg("--out")
        .arg(&map)
        .output()
        .unwrap();
    let report: serde_json::Value = serde_json::from_str(&stdout_of(&out)).unwrap();
    assert_eq!(report["method"], "identity");
    let lines = std::fs::read_to_string(&map).unwrap();
    assert_eq!(lines.lines().next(), Some("1"));
    let failing = runner()
        .args(["match", "--method", "failing", "--methods-file"])
        .arg(&file)
        .arg(data.join("0001.null.0.off"))
        .arg(data.join("0001.isometry.1.off"))
        .output()
        .unwrap();
    assert_eq!(failing.status.code(), Some(2));
    let err = String::from_utf8_lossy(&failing.stderr);
    assert!(err.contains("exited with code 1"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
