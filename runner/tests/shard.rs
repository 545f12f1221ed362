//! A sweep split into shards run as separate processes, then merged: the
//! same tables as the sweep in one process, byte for byte, whether each
//! shard wrote its own directory or all wrote one; the shards' runs are
//! disjoint and cover the sweep; a run recorded twice with different results
//! is refused by the merge.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;

use common::{runner, stdout_of};

const TABLES: [&str; 4] = ["tables.md", "tables.csv", "tables.tex", "tables.json"];

fn sweep_command(data: &Path, out: &Path, shard: Option<&str>) -> Command {
    let mut c = common::small_sweep(data, out, "sm1,lb2,x-fail");
    if let Some(s) = shard {
        c.args(["--shard", s]);
    }
    c
}

fn merge(results: &[&Path], out: Option<&Path>) -> Output {
    let mut c = runner();
    c.arg("tables").arg("--results").args(results);
    if let Some(o) = out {
        c.arg("--out").arg(o);
    }
    c.output().unwrap()
}

/// The records a directory holds, as `METHOD/PAIR.json`, sorted.
fn records(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let Ok(methods) = std::fs::read_dir(dir.join("records")) else {
        return out;
    };
    for m in methods {
        let m = m.unwrap();
        for r in std::fs::read_dir(m.path()).unwrap() {
            out.push(format!(
                "{}/{}",
                m.file_name().to_string_lossy(),
                r.unwrap().file_name().to_string_lossy()
            ));
        }
    }
    out.sort();
    out
}

fn same_tables(a: &Path, b: &Path) {
    for t in TABLES {
        let (x, y) = (
            std::fs::read(a.join(t)).unwrap(),
            std::fs::read(b.join(t)).unwrap(),
        );
        assert!(x == y, "{t} of {} and {} differ", a.display(), b.display());
    }
}

#[test]
fn three_shards_merged_give_the_tables_of_one_sweep_byte_for_byte() {
    let dir = common::scratch("shard", "three");
    let data = dir.join("data");
    common::creature_dataset(&data, &[("1", "biped"), ("2", "quadruped")]);
    let one = dir.join("one");
    let s = stdout_of(&sweep_command(&data, &one, None).output().unwrap());
    assert!(
        s.contains("12 pairs x 3 methods: 24 scored, 12 failed"),
        "{s}"
    );

    // Three processes at once, each into its own directory.
    let shards: Vec<PathBuf> = (1..=3).map(|i| dir.join(format!("shard{i}"))).collect();
    let running: Vec<std::process::Child> = shards
        .iter()
        .enumerate()
        .map(|(i, out)| {
            sweep_command(&data, out, Some(&format!("{}/3", i + 1)))
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for child in running {
        let out = child.wait_with_output().unwrap();
        let s = stdout_of(&out);
        assert!(s.contains("of the sweep's 36 runs"), "{s}");
    }
    // Disjoint, and together the one-process sweep's runs.
    let mut all: Vec<String> = shards.iter().flat_map(|d| records(d)).collect();
    let n = all.len();
    all.sort();
    all.dedup();
    assert_eq!(n, all.len(), "a run in two shards");
    assert_eq!(all, records(&one));
    for d in &shards {
        assert!(records(d).len() < 36, "{}: every run", d.display());
    }

    let merged = dir.join("merged");
    let refs: Vec<&Path> = shards.iter().map(PathBuf::as_path).collect();
    let s = stdout_of(&merge(&refs, Some(&merged)));
    assert!(
        s.contains("36 records (0 runs recorded in more than one"),
        "{s}"
    );
    same_tables(&one, &merged);
    assert_eq!(records(&merged), records(&one));
    // The maps came along (what the report draws).
    let map = merged.join("maps").join("sm1").join("0001.isometry.1.map");
    assert!(map.is_file(), "{}", map.display());

    // The three shards into one directory, one after the other.
    let shared = dir.join("shared");
    for i in 1..=3 {
        let out = sweep_command(&data, &shared, Some(&format!("{i}/3")))
            .output()
            .unwrap();
        stdout_of(&out);
    }
    stdout_of(&merge(&[&shared], None));
    same_tables(&one, &shared);

    // The same run in two directories: accepted when its result is the
    // same (the time may differ), refused otherwise.
    let again = dir.join("again");
    let rec = "records/sm1/0001.isometry.1.json";
    let owner = shards.iter().find(|d| d.join(rec).is_file()).unwrap();
    std::fs::create_dir_all(again.join("records/sm1")).unwrap();
    std::fs::copy(owner.join("sweep.json"), again.join("sweep.json")).unwrap();
    let mut r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(owner.join(rec)).unwrap()).unwrap();
    r["seconds"] = serde_json::json!(123.0);
    std::fs::write(again.join(rec), r.to_string()).unwrap();
    let mut with_again = refs.clone();
    with_again.push(&again);
    let s = stdout_of(&merge(&with_again, Some(&dir.join("merged2"))));
    assert!(
        s.contains("36 records (1 runs recorded in more than one"),
        "{s}"
    );
    same_tables(&one, &dir.join("merged2"));
    // Another result that can be a measure's (D the chosen reading's mean).
    for reading in ["d", "direct_mean", "symmetric_mean"] {
        r["score"][reading] = serde_json::json!(99.0);
    }
    std::fs::write(again.join(rec), r.to_string()).unwrap();
    let out = merge(&with_again, Some(&dir.join("merged3")));
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("sm1 on 0001.isometry.1 is recorded in")
            && e.contains("with different results")
            && e.lines().count() == 1,
        "{e}"
    );
    assert!(!dir.join("merged3").join("tables.md").exists());

    // Several directories need somewhere to go; a bad shard is refused.
    let out = merge(&refs, None);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("needs --out DIR"));
    for bad in ["0/3", "4/3", "2"] {
        let out = sweep_command(&data, &dir.join("bad"), Some(bad))
            .output()
            .unwrap();
        assert!(!out.status.success(), "{bad}");
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains("--shard") && e.contains(bad), "{bad}: {e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
