//! Stops (issue 53): a signal to a sweep ends every running program's
//! group and removes its directory, keeps the finished records and leaves a
//! directory that `--resume` finishes; a built-in method past its
//! time-out stops and frees its cores; a program's output is capped.

#![allow(clippy::unwrap_used)]

mod common;

use common::{external_fixture, record, runner, stdout_of};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    common::scratch("stops", name)
}

/// Whether any process of group `pgid` is alive (zombies excepted).
fn group_alive(pgid: &str) -> bool {
    std::fs::read_dir("/proc")
        .unwrap()
        .filter_map(|e| e.ok())
        .any(|e| {
            let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
                return false;
            };
            let fields: Vec<&str> = stat
                .rsplit(')')
                .next()
                .unwrap_or("")
                .split_whitespace()
                .collect();
            // After the command: state, ppid, pgrp.
            fields.len() > 2 && fields[2] == pgid && !matches!(fields[0], "Z" | "X")
        })
}

/// A child process killed when the test ends, passed or not.
struct Reaped(std::process::Child);

impl Drop for Reaped {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn methods_file(dir: &Path, entry: &str) -> PathBuf {
    let path = dir.join("methods.toml");
    std::fs::write(&path, entry).unwrap();
    path
}

fn sweep(data: &Path, out: &Path, file: &Path, extra: &[&str]) -> std::process::Command {
    let mut c = runner();
    c.args([
        "--quiet",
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
    .args(extra);
    c
}

#[test]
fn sigterm_ends_a_programs_group_and_resume_finishes_the_sweep() {
    let dir = scratch("sigterm");
    let data = dir.join("data");
    common::creature_dataset(&data, &[("1", "quadruped")]);
    let (hold, dirs, groups) = (
        dir.join("hold"),
        dir.join("dirs.txt"),
        dir.join("groups.txt"),
    );
    let entry = format!(
        "[[method]]\nname = \"sleepy\"\ncommand = [\"sh\", \"{}\", \"{{null}}\", \"{{target}}\", \"{{out}}\"]\ndensity = \"dense\"\nenv = {{ HOLD = \"{}\", DIRS = \"{}\", GROUPS = \"{}\" }}\n",
        external_fixture("sleepy.sh"),
        hold.display(),
        dirs.display(),
        groups.display()
    );
    let file = methods_file(&dir, &entry);
    // The whole sweep, uninterrupted, for its tables.
    let whole = dir.join("whole");
    stdout_of(&sweep(&data, &whole, &file, &[]).output().unwrap());
    // The sweep again, held in its program on its first pair, then SIGTERM.
    std::fs::write(&hold, "").unwrap();
    let out = dir.join("out");
    let mut child = Reaped(sweep(&data, &out, &file, &[]).spawn().unwrap());
    let child = &mut child.0;
    let started = Instant::now();
    while !groups.exists() && started.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(200));
    // Two pairs run at once: one program each.
    let lines = |f: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(f).unwrap();
        text.lines().map(str::to_string).collect()
    };
    let (group_ids, run_dirs) = (lines(&groups), lines(&dirs));
    for (group, run_dir) in group_ids.iter().zip(&run_dirs) {
        assert!(
            group_alive(group) && Path::new(run_dir).is_dir(),
            "group {group}, directory {run_dir}"
        );
    }
    let sent = Instant::now();
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(child.id() as i32),
        nix::sys::signal::Signal::SIGTERM,
    )
    .unwrap();
    let status = child.wait().unwrap();
    let took = sent.elapsed();
    assert_eq!(status.code(), Some(143), "{status:?}");
    for (group, run_dir) in group_ids.iter().zip(&run_dirs) {
        assert!(
            !group_alive(group),
            "the program's group {group} outlived the sweep"
        );
        assert!(!Path::new(run_dir).exists(), "{run_dir} was left behind");
    }
    assert!(
        took < Duration::from_secs(2),
        "the sweep took {took:?} to stop"
    );
    // Nothing recorded of the stopped run; resumed, the tables are the whole run's.
    std::fs::remove_file(&hold).unwrap();
    stdout_of(&sweep(&data, &out, &file, &["--resume"]).output().unwrap());
    assert_eq!(
        std::fs::read_to_string(out.join("tables.md")).unwrap(),
        std::fs::read_to_string(whole.join("tables.md")).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_built_in_method_past_its_time_out_stops_and_its_record_says_so() {
    let dir = scratch("spin");
    let data = dir.join("data");
    common::creature_dataset(&data, &[("1", "quadruped")]);
    let out = dir.join("out");
    let run = runner()
        .args(["--quiet", "--methods", "x-spin", "--classes", "isometry"])
        .args([
            "--strengths",
            "1,2",
            "--pairs-at-once",
            "1",
            "--pair-timeout",
            "0.5",
        ])
        .arg("--data")
        .arg(&data)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let said = stdout_of(&run);
    assert!(said.contains("0 scored, 0 failed, 2 timed out"), "{said}");
    for pair in ["0001.isometry.1", "0001.isometry.2"] {
        let r = record(&out, "x-spin", pair);
        assert_eq!(r["status"], "timeout");
        // Stopped by its own check, not given up on.
        let msg = r["message"].as_str().unwrap();
        assert!(msg.contains("stopped at its time-out of 0.5 s"), "{msg}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_built_in_method_stops_by_its_own_checks_within_the_grace() {
    // A time-out inside each method's run (fm takes about 1.3 s a pair
    // here, SM 0.6 s, LB and GMDS 0.25-0.5 s): every run that passes it
    // must stop by its own checks, never be given up on.
    let dir = scratch("built-in-stops");
    let data = dir.join("data");
    common::creature_dataset(&data, &[("1", "quadruped")]);
    let out = dir.join("out");
    let run = runner()
        .args(["--quiet", "--all-methods", "--classes", "isometry,holes"])
        .args([
            "--strengths",
            "1",
            "--pairs-at-once",
            "1",
            "--pair-timeout",
            "0.2",
        ])
        .arg("--data")
        .arg(&data)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    stdout_of(&run);
    let mut stopped = Vec::new();
    for method in ["sm1", "sm2", "lb1", "lb2", "gmds", "fm"] {
        for pair in ["0001.isometry.1", "0001.holes.1"] {
            let r = record(&out, method, pair);
            let msg = r["message"].as_str().unwrap_or("");
            match r["status"].as_str() {
                Some("ok") => {}
                Some("timeout") => {
                    // Stopped by its own check, or answered late: either
                    // way it ended within the grace, not given up on.
                    assert!(
                        msg == "stopped at its time-out of 0.2 s"
                            || msg.starts_with("answered after"),
                        "{method} {pair}: {msg}"
                    );
                    stopped.push(format!("{method} {pair}"));
                }
                other => panic!("{method} {pair}: {other:?} {msg}"),
            }
        }
    }
    // fm and SM take longer than the time-out on both pairs.
    for must in ["fm", "sm1", "sm2"] {
        let count = stopped
            .iter()
            .filter(|s| s.starts_with(&format!("{must} ")))
            .count();
        assert_eq!(count, 2, "{stopped:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_programs_output_is_capped_and_the_record_says_how_much_it_wrote() {
    let dir = scratch("chatty");
    let data = dir.join("data");
    common::creature_dataset(&data, &[("1", "quadruped")]);
    let entry = format!(
        "[[method]]\nname = \"chatty\"\ncommand = [\"sh\", \"{}\", \"{{null}}\", \"{{target}}\", \"{{out}}\"]\ndensity = \"dense\"\n",
        external_fixture("chatty.sh"),
    );
    let file = methods_file(&dir, &entry);
    let out = dir.join("out");
    stdout_of(
        &runner()
            .args(["--quiet", "--classes", "isometry", "--strengths", "1"])
            .arg("--data")
            .arg(&data)
            .arg("--out")
            .arg(&out)
            .arg("--methods-file")
            .arg(&file)
            .output()
            .unwrap(),
    );
    let r = record(&out, "chatty", "0001.isometry.1");
    assert_eq!(r["status"], "ok", "{r}");
    let diagnostic = |name: &str| {
        r["diagnostics"]
            .as_array()
            .unwrap()
            .iter()
            .find(|d| d[0] == name)
            .map(|d| d[1].as_f64().unwrap())
    };
    assert_eq!(diagnostic("stderr_bytes"), Some(50_000_000.0));
    assert_eq!(diagnostic("output_truncated"), Some(1.0));
    std::fs::remove_dir_all(&dir).unwrap();
}
