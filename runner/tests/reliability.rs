//! What the runner promises for hostile but fair use (docs/reliability.md):
//! outputs that never damage what they replace, resumes that cannot mix
//! settings, one sweep per directory, quiet ends on a closed pipe, option
//! values checked, and messages that name the real problem.

#![allow(clippy::unwrap_used)]

mod common;

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures")
        .join(name)
}

/// The standard error of a failed run: exit 2, one line, no panic.
fn one_line_failure(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// `geodesic` of the octahedron from vertex 0 into `out`.
fn geodesic_into(out: &Path) -> Output {
    common::runner()
        .arg("geodesic")
        .arg(fixture("octahedron.off"))
        .args(["--source", "0", "--out"])
        .arg(out)
        .output()
        .unwrap()
}

/// Files in `dir` whose name holds `.tmp` (a write's leftovers).
fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.contains(".tmp"))
        .collect()
}

#[test]
fn a_symlink_is_written_through_and_stays_a_link() {
    let dir = common::scratch("reliability", "symlink");
    let target = dir.join("distances.txt");
    std::fs::write(&target, "old\n").unwrap();
    let link = dir.join("link.txt");
    std::os::unix::fs::symlink("distances.txt", &link).unwrap();
    common::stdout_of(&geodesic_into(&link));
    let meta = std::fs::symlink_metadata(&link).unwrap();
    assert!(
        meta.file_type().is_symlink(),
        "the link was replaced by a file"
    );
    let text = std::fs::read_to_string(&target).unwrap();
    assert_eq!(text.lines().count(), 6, "{text}");
    assert!(text.starts_with("0.000000"), "{text}");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[test]
fn a_fifo_is_written_through_and_stays_a_fifo() {
    let dir = common::scratch("reliability", "fifo");
    let fifo = dir.join("pipe");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success(), "mkfifo failed");
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    common::stdout_of(&geodesic_into(&fifo));
    // Checked before the reader is joined: had the FIFO been replaced, the
    // reader would wait for a writer for ever.
    let meta = std::fs::symlink_metadata(&fifo).unwrap();
    assert!(meta.file_type().is_fifo(), "the FIFO was replaced");
    let text = reader.join().unwrap();
    assert_eq!(text.lines().count(), 6, "{text}");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[test]
fn a_character_device_is_written_through_and_stays_a_device() {
    let dir = common::scratch("reliability", "device");
    let device = dir.join("null");
    // The device of /dev/null (1, 3), made where root may make one.
    let made = Command::new("mknod")
        .arg(&device)
        .args(["c", "1", "3"])
        .stderr(Stdio::null())
        .status();
    let path = if made.is_ok_and(|s| s.success()) {
        device
    } else {
        eprintln!("mknod not permitted here: writing to /dev/null itself instead");
        PathBuf::from("/dev/null")
    };
    common::stdout_of(&geodesic_into(&path));
    let meta = std::fs::symlink_metadata(&path).unwrap();
    assert!(
        meta.file_type().is_char_device(),
        "{} was replaced",
        path.display()
    );
    assert!(leftovers(path.parent().unwrap()).is_empty());
}

#[test]
fn a_directory_as_output_is_refused_before_any_work() {
    let dir = common::scratch("reliability", "directory");
    let err = one_line_failure(&geodesic_into(&dir));
    assert!(err.contains("is a directory, expected a file"), "{err}");
    // `match` refuses before reading the meshes: a mesh that does not exist
    // is not what it complains about.
    let out = common::runner()
        .args([
            "match",
            "no-such-null.off",
            "no-such-target.off",
            "--method",
            "sm1",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let err = one_line_failure(&out);
    assert!(
        err.contains("is a directory") && !err.contains("no-such"),
        "{err}"
    );
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    // A sweep's --out that is a file.
    let file = dir.join("results.txt");
    std::fs::write(&file, "mine\n").unwrap();
    let out = common::runner()
        .args(["--methods", "sm1", "--quiet", "--out"])
        .arg(&file)
        .output()
        .unwrap();
    let err = one_line_failure(&out);
    assert!(err.contains("exists and is not a directory"), "{err}");
    assert!(!err.contains("os error 17"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine\n");
}

/// Run `cmd` with standard output a pipe whose reader is already closed.
fn with_closed_stdout(cmd: &mut Command) -> Output {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    cmd.stdout(writer).stderr(Stdio::piped());
    cmd.output().unwrap()
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_one_line() {
    let mesh = fixture("octahedron.off");
    let commands: Vec<Vec<String>> = vec![
        vec!["--version".into()],
        vec!["mesh-info".into(), mesh.display().to_string()],
        vec![
            "spectrum".into(),
            mesh.display().to_string(),
            "--k".into(),
            "3".into(),
        ],
        vec![
            "geodesic".into(),
            mesh.display().to_string(),
            "--source".into(),
            "0".into(),
        ],
    ];
    for args in &commands {
        let out = with_closed_stdout(common::runner().args(args));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(141), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?}: {err}");
        let full = common::runner()
            .args(args)
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        let err = one_line_failure(&full);
        assert!(err.contains("No space left on device"), "{args:?}: {err}");
    }
    // A picture written to a full device fails, and says so.
    let out = common::runner()
        .args([
            "render",
            "--creature",
            "biped",
            "--vertices",
            "2000",
            "--out",
            "/dev/full",
        ])
        .output()
        .unwrap();
    let err = one_line_failure(&out);
    assert!(
        err.contains("/dev/full") && err.contains("No space left"),
        "{err}"
    );
}

#[test]
fn bad_time_outs_are_named_not_panicked_on() {
    for bad in ["nan", "inf", "1e30", "-1", "0", "soon"] {
        let out = common::runner()
            .args([
                "--methods",
                "sm1",
                "--pair-timeout",
                bad,
                "--out",
                "/nonexistent/x",
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {err}");
        assert!(
            err.contains("--pair-timeout") && !err.contains("panicked"),
            "{bad}: {err}"
        );
        assert!(!err.contains("unexpected argument"), "{bad}: {err}");
    }
}

#[test]
fn readers_name_the_real_problem() {
    let dir = common::scratch("reliability", "readers");
    // An OFF with a UTF-8 byte order mark is read.
    let mut bom = b"\xef\xbb\xbf".to_vec();
    bom.extend(std::fs::read(fixture("octahedron.off")).unwrap());
    let with_bom = dir.join("bom.off");
    std::fs::write(&with_bom, bom).unwrap();
    let info = common::json_of(common::runner().arg("mesh-info").arg(&with_bom));
    assert_eq!(info["vertices"], 6);
    // A PLY property of an unknown type is named in a sentence.
    let ply = dir.join("typo.ply");
    std::fs::write(
        &ply,
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty flaot x\nproperty float y\n\
         property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
         0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    )
    .unwrap();
    let out = common::runner()
        .arg("mesh-info")
        .arg(&ply)
        .output()
        .unwrap();
    let err = one_line_failure(&out);
    assert!(
        err.contains("typo.ply:4:") && err.contains("unknown property type `flaot`"),
        "{err}"
    );
    assert!(!err.contains("ParseError") && !err.contains('{'), "{err}");
}

/// A dataset of the quadruped at 2000 vertices, made once per test.
fn quadruped(dir: &Path) -> PathBuf {
    let data = dir.join("data");
    common::creature_dataset(&data, &[("1", "quadruped")]);
    data
}

/// The sweep of sm1 on the isometry and noise pairs of strength 1.
fn sweep(data: &Path, out: &Path) -> Command {
    let mut c = common::runner();
    c.args(["--quiet", "--no-maps", "--methods", "sm1"])
        .args(["--classes", "isometry,noise", "--strengths", "1"])
        .arg("--data")
        .arg(data)
        .arg("--out")
        .arg(out);
    c
}

#[test]
fn resume_refuses_records_of_other_settings_and_force_runs_them_again() {
    let dir = common::scratch("reliability", "resume");
    let data = quadruped(&dir);
    let out = dir.join("results");
    common::stdout_of(&sweep(&data, &out).output().unwrap());
    let record = out.join("records/sm1/0001.noise.1.json");
    let first = std::fs::read_to_string(&record).unwrap();
    let plan = std::fs::read_to_string(out.join("sweep.json")).unwrap();
    // A built-in method's record names every parameter it ran with, so a
    // build that changes a default does not resume over it.
    let recorded: serde_json::Value = serde_json::from_str(&first).unwrap();
    assert_eq!(
        recorded["provenance"]["method"],
        format!("sm1 {:?}", spectral_matching::SmParams::default()),
        "{recorded}"
    );

    // The same settings: nothing runs again.
    common::stdout_of(&sweep(&data, &out).arg("--resume").output().unwrap());
    assert_eq!(std::fs::read_to_string(&record).unwrap(), first);

    // Another measure: refused, nothing touched.
    let out_again = sweep(&data, &out)
        .args(["--resume", "--eval-samples", "300"])
        .output()
        .unwrap();
    let err = one_line_failure(&out_again);
    assert!(
        err.contains("2 recorded runs were made under other settings"),
        "{err}"
    );
    assert!(
        err.contains("measure `eval_samples all, geodesics fmm` then"),
        "{err}"
    );
    assert!(err.contains("--force"), "{err}");
    assert_eq!(std::fs::read_to_string(&record).unwrap(), first);
    assert_eq!(
        std::fs::read_to_string(out.join("sweep.json")).unwrap(),
        plan
    );

    // A pair whose files changed: the dataset's digest names it.
    let labels = data.join("0001.noise.1.labels");
    let mut text = std::fs::read_to_string(&labels).unwrap();
    text.push('\n');
    std::fs::write(&labels, text).unwrap();
    let err = one_line_failure(&sweep(&data, &out).arg("--resume").output().unwrap());
    assert!(
        err.contains("1 recorded runs") && err.contains("0001.noise.1"),
        "{err}"
    );
    assert!(err.contains("dataset files"), "{err}");

    // --force runs the mismatched ones again, under the settings of now.
    let forced = sweep(&data, &out)
        .args(["--resume", "--force", "--eval-samples", "300"])
        .output()
        .unwrap();
    common::stdout_of(&forced);
    let now: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    assert_eq!(
        now["provenance"]["measure"], "eval_samples 300, geodesics fmm",
        "{now}"
    );
}

#[test]
fn a_second_sweep_into_a_directory_is_refused_until_the_first_is_gone() {
    let dir = common::scratch("reliability", "lock");
    let data = quadruped(&dir);
    let out = dir.join("results");
    std::fs::create_dir_all(&out).unwrap();
    // A sweep held by a live process (this test's child) ...
    let mut holder = Command::new("sleep").arg("60").spawn().unwrap();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .unwrap()
        .trim()
        .to_string();
    let lock = serde_json::json!({"pid": holder.id(), "host": host, "shard": null});
    std::fs::write(out.join(".lock"), lock.to_string()).unwrap();
    let err = one_line_failure(&sweep(&data, &out).output().unwrap());
    assert!(err.contains("another sweep is writing here"), "{err}");
    assert!(err.contains(&format!("pid {}", holder.id())), "{err}");
    assert!(
        !out.join("records").exists(),
        "the refused sweep wrote records"
    );
    // ... and once it is gone (killed: its lock stays, stale), the sweep runs.
    holder.kill().unwrap();
    holder.wait().unwrap();
    common::stdout_of(&sweep(&data, &out).output().unwrap());
    assert!(out.join("records/sm1/0001.isometry.1.json").is_file());
    assert!(!out.join(".lock").exists(), "the lock outlived its sweep");

    // A sweep and `tables` whose reader has gone end quietly, the records
    // and tables written.
    let piped = dir.join("piped");
    let closed = with_closed_stdout(&mut sweep(&data, &piped));
    assert_eq!(
        closed.status.code(),
        Some(141),
        "{}",
        String::from_utf8_lossy(&closed.stderr)
    );
    assert!(
        closed.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&closed.stderr)
    );
    assert!(piped.join("records/sm1/0001.noise.1.json").is_file());
    assert!(piped.join("tables.md").is_file());
    let closed = with_closed_stdout(common::runner().args(["tables", "--results"]).arg(&piped));
    assert_eq!(closed.status.code(), Some(141));
    let closed = with_closed_stdout(common::runner().arg("dataset-info").arg(&data));
    assert_eq!(closed.status.code(), Some(141));

    // An unreadable record is counted and named by `tables`.
    let record = out.join("records/sm1/0001.noise.1.json");
    std::fs::write(&record, "{ not json").unwrap();
    let tables = common::runner()
        .args(["tables", "--results"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&tables.stderr);
    assert!(tables.status.success(), "{err}");
    assert!(err.contains("1 record files cannot be read"), "{err}");
    assert!(err.contains("0001.noise.1.json"), "{err}");

    // --strict fails a sweep whose dataset has unusable files.
    std::fs::write(data.join("0001.holes.1.off"), "OFF\n3 1 0\n").unwrap();
    let strict = sweep(&data, &dir.join("strict"))
        .arg("--strict")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&strict.stderr);
    assert_eq!(strict.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot be used"), "{err}");

    // `evaluate` names the real problem of an unusable pair.
    let map = dir.join("map.txt");
    std::fs::write(&map, "1\n").unwrap();
    let out = common::runner()
        .args(["evaluate", "--pair", "0001.holes.1", "--data"])
        .arg(&data)
        .arg("--map")
        .arg(&map)
        .output()
        .unwrap();
    let err = one_line_failure(&out);
    assert!(
        err.contains("0001.holes.1") && !err.contains("missing"),
        "{err}"
    );
}

#[test]
fn map_and_method_errors_say_where() {
    let dir = common::scratch("reliability", "maps");
    let data = quadruped(&dir);
    let y = data.join("0001.isometry.1.off");
    let x = data.join("0001.null.0.off");
    let n_y = common::json_of(common::runner().arg("mesh-info").arg(&y))["vertices"]
        .as_u64()
        .unwrap() as usize;
    let n_x = common::json_of(common::runner().arg("mesh-info").arg(&x))["vertices"]
        .as_u64()
        .unwrap();
    // A dense map whose third line names a vertex X does not have.
    let mut lines: Vec<String> = (1..=n_y).map(|v| v.min(n_x as usize).to_string()).collect();
    lines[2] = (n_x + 1).to_string();
    let map = dir.join("bad.map");
    std::fs::write(&map, lines.join("\n") + "\n").unwrap();
    let out = common::runner()
        .args(["evaluate", "--pair", "0001.isometry.1", "--data"])
        .arg(&data)
        .arg("--map")
        .arg(&map)
        .output()
        .unwrap();
    let err = one_line_failure(&out);
    assert!(err.contains("bad.map:3:"), "{err}");
    assert!(
        err.contains(&format!("vertex {} is not a vertex of X", n_x + 1)),
        "{err}"
    );
    assert!(err.contains("numbered from 1"), "{err}");
    assert_eq!(err.matches("invalid correspondence").count(), 0, "{err}");

    // A method's error names the shape and its file: Y with a vertex on no face.
    let text = std::fs::read_to_string(&y).unwrap();
    let mut rows: Vec<&str> = text.lines().collect();
    let counts: Vec<usize> = rows[1]
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    let header = format!("{} {} 0", counts[0] + 1, counts[1]);
    rows[1] = &header;
    rows.insert(2 + counts[0], "9 9 9");
    let stray = dir.join("stray.off");
    std::fs::write(&stray, rows.join("\n") + "\n").unwrap();
    let out = common::runner()
        .arg("match")
        .arg(&x)
        .arg(&stray)
        .args(["--method", "lb1", "--out"])
        .arg(dir.join("m.map"))
        .output()
        .unwrap();
    let err = one_line_failure(&out);
    assert!(err.contains(&format!("Y = {}", stray.display())), "{err}");
    assert!(err.contains("belongs to no face"), "{err}");
}
