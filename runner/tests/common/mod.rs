//! Helpers the runner's integration tests share: the binary, scratch
//! directories, small generated datasets and the checks of a run's output.

#![allow(clippy::unwrap_used, dead_code)] // each test file uses some of them

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The runner binary built for these tests.
pub fn runner() -> Command {
    Command::new(env!("CARGO_BIN_EXE_runner"))
}

/// A fresh, empty directory for test `name` of the file `file`.
pub fn scratch(file: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("{file}-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The datasets of `creatures` (id, name) at 2000 vertices, in `dir`.
pub fn creature_dataset(dir: &Path, creatures: &[(&str, &str)]) {
    for (id, creature) in creatures {
        let out = runner()
            .args([
                "generate",
                "--creature",
                creature,
                "--vertices",
                "2000",
                "--id",
                id,
                "--out",
            ])
            .arg(dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// The selection of the small sweeps: three classes at strengths 1 and 2.
pub const SMALL_SELECTION: [&str; 4] = ["--classes", "isometry,noise,holes", "--strengths", "1,2"];

/// The quiet sweep of `methods` over [`SMALL_SELECTION`] of `data` into `out`.
pub fn small_sweep(data: &Path, out: &Path, methods: &str) -> Command {
    let mut c = runner();
    c.arg("--quiet")
        .args(SMALL_SELECTION)
        .args(["--methods", methods])
        .arg("--data")
        .arg(data)
        .arg("--out")
        .arg(out);
    c
}

/// The standard output of a successful run.
pub fn stdout_of(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// The record of `(method, pair)` in the results directory `out`.
pub fn record(out: &Path, method: &str, pair: &str) -> serde_json::Value {
    let path = out
        .join("records")
        .join(method)
        .join(format!("{pair}.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// The path of the external-program fixture `name` (`fixtures/external`).
pub fn external_fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures/external")
        .join(name)
        .display()
        .to_string()
}

/// Run `cmd`, expect success, parse its standard output as JSON.
pub fn json_of(cmd: &mut Command) -> serde_json::Value {
    serde_json::from_str(&stdout_of(&cmd.output().unwrap())).unwrap()
}

/// `runner score --quiet --name NAME --data DATA --maps MAPS --out OUT`,
/// expected to succeed: its standard output.
pub fn score(data: &Path, maps: &Path, name: &str, out: &Path) -> String {
    stdout_of(
        &runner()
            .args(["score", "--quiet", "--name", name, "--data"])
            .arg(data)
            .arg("--maps")
            .arg(maps)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap(),
    )
}
