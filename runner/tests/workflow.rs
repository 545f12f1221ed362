//! The Snakemake workflow (`workflow/Snakefile`) on a small sweep: its
//! shards' jobs, the merge and the report, with the same tables as the sweep
//! in one process, byte for byte. Needs snakemake (`SNAKEMAKE`, the venv of
//! `scripts/setup-workflow.sh`, or `PATH`): skipped with a message without
//! it, and a failure when `CI` is set (`.ci/run` installs it).

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::stdout_of;

/// The snakemake to run, if there is one.
fn snakemake() -> Option<PathBuf> {
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Some(p) = std::env::var_os("SNAKEMAKE") {
        candidates.push(p.into());
    }
    let cache = std::env::var_os("SHREC10_CACHE")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("XDG_CACHE_HOME").map(|c| Path::new(&c).join("shrec10-rs")))
        .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".cache/shrec10-rs")));
    if let Some(c) = cache {
        candidates.push(c.join("venv-workflow/bin/snakemake"));
    }
    candidates.push("snakemake".into());
    candidates.into_iter().find(|c| {
        Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

#[test]
fn the_workflow_gives_the_tables_of_one_sweep() {
    let Some(snakemake) = snakemake() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but snakemake is missing: .ci/run installs it with scripts/setup-workflow.sh"
        );
        eprintln!("skipped: snakemake is not installed (scripts/setup-workflow.sh)");
        return;
    };
    let dir = common::scratch("workflow", "small");
    let data = dir.join("data");
    common::creature_dataset(&data, &[("1", "biped"), ("2", "quadruped")]);
    let one = dir.join("one");
    stdout_of(
        &common::small_sweep(&data, &one, "sm1,lb2")
            .output()
            .unwrap(),
    );
    let snakefile = Path::new(env!("CARGO_MANIFEST_DIR")).join("../workflow/Snakefile");
    let out = dir.join("wf");
    let run = Command::new(&snakemake)
        .arg("-s")
        .arg(&snakefile)
        .arg("--directory")
        .arg(&dir)
        .args(["--cores", "2", "--quiet", "--config"])
        .arg(format!("runner={}", env!("CARGO_BIN_EXE_runner")))
        .arg(format!("data={}", data.display()))
        .arg(format!("out={}", out.display()))
        .args(["methods=sm1,lb2", "shards=3", "threads=1"])
        .arg(format!("args={}", common::SMALL_SELECTION.join(" ")))
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "snakemake failed:\n{}\n{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    for t in ["tables.md", "tables.csv", "tables.tex", "tables.json"] {
        assert!(
            std::fs::read(one.join(t)).unwrap() == std::fs::read(out.join(t)).unwrap(),
            "{t} differs from the one-process sweep's"
        );
    }
    for i in 1..=3 {
        assert!(
            out.join("shards")
                .join(i.to_string())
                .join("sweep.json")
                .is_file()
        );
    }
    assert!(out.join("report.html").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}
