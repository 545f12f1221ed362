//! The runner's command-line contract: JSON on success, one line and exit code 2
//! on bad input.

#![allow(clippy::unwrap_used)] // test helpers: a failed call is a failed test

use std::path::PathBuf;

mod common;

use common::{json_of, runner};

/// Run with `args` on the octahedron; expect exit code 2 and an error containing
/// `message`, on one line unless it is a usage error (clap adds a hint line).
fn fails_on_octahedron(args: &[&str], message: &str) {
    let usage = message.starts_with("unknown geodesic method");
    let out = runner()
        .args(args)
        .arg(fixture("octahedron.off"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains(message), "{args:?}: {err}");
    if !usage {
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
}

/// Run with `args` followed by the octahedron fixture; expect success.
fn succeeds_on_octahedron(args: &[&str]) -> std::process::Output {
    let out = runner()
        .args(args)
        .arg(fixture("octahedron.off"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures")
        .join(name)
}

#[test]
fn mesh_info_reports_the_octahedron() {
    let out = runner()
        .arg("mesh-info")
        .arg(fixture("octahedron.off"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["vertices"], 6);
    assert_eq!(v["faces"], 8);
    assert_eq!(v["edges"], 12);
    assert_eq!(v["components"], 1);
    assert_eq!(v["boundary_loops"], 0);
    assert_eq!(v["genus"], 0);
    assert_eq!(v["manifold"], true);
    assert_eq!(v["degenerate_faces"], 0);
    let area = v["area"].as_f64().unwrap();
    assert!((area - 4.0 * 3f64.sqrt()).abs() < 1e-12);
    assert!((v["mean_edge_length"].as_f64().unwrap() - 2f64.sqrt()).abs() < 1e-12);
}

#[test]
fn bad_input_exits_2_with_one_line() {
    for name in [
        "bad/nan_coordinate.off",
        "bad/truncated_faces.off",
        "bad/binary_garbage.off",
        "missing.off",
    ] {
        let out = runner()
            .arg("mesh-info")
            .arg(fixture(name))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.starts_with("error: "), "{name}: {err}");
        assert!(
            err.contains(name.trim_start_matches("bad/")),
            "{name}: {err}"
        );
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn spectrum_of_the_octahedron() {
    let out = succeeds_on_octahedron(&["spectrum", "--k", "4", "--laplacian", "cotan"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ev: Vec<f64> = v["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(ev.len(), 4);
    assert_eq!(ev[0], 0.0);
    // The octahedron's symmetry gives a triple first eigenvalue.
    assert!(
        (ev[1] - ev[3]).abs() < 1e-9 * ev[1] && ev[1] > 0.0,
        "{ev:?}"
    );
    assert!(v["max_residual"].as_f64().unwrap() < 1e-8);
    // Too many eigenpairs for 6 vertices: a clear error.
    fails_on_octahedron(
        &["spectrum", "--k", "7"],
        "mesh too small: 6 vertices, 7 needed for the eigenpairs requested",
    );
}

#[test]
fn geodesic_writes_one_column_per_source() {
    let dir = std::env::temp_dir().join(format!("runner-geo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out_file = dir.join("d.txt");
    let out_arg = out_file.to_string_lossy().to_string();
    succeeds_on_octahedron(&[
        "geodesic", "--source", "0,4", "--method", "fmm", "--out", &out_arg,
    ]);
    let text = std::fs::read_to_string(&out_file).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 6);
    assert!(rows.iter().all(|r| r.len() == 2));
    // Vertex 0 = (1, 0, 0): its neighbours are one edge (sqrt 2) away; the
    // shortest path to its antipode (vertex 1) crosses two faces, sqrt 6 long
    // once they are unfolded (shorter than the two edges, 2 sqrt 2).
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[2][0] - 2f64.sqrt()).abs() < 1e-6);
    assert!((rows[1][0] - 6f64.sqrt()).abs() < 1e-6, "{}", rows[1][0]);
    assert_eq!(rows[4][1], 0.0);
    std::fs::remove_dir_all(&dir).unwrap();
    // Bad source and bad method: one line, exit 2.
    fails_on_octahedron(
        &["geodesic", "--source", "6"],
        "source vertex 6 out of range (6 vertices)",
    );
    fails_on_octahedron(
        &["geodesic", "--source", "0", "--method", "exact"],
        "unknown geodesic method `exact`",
    );
}

fn scratch(name: &str) -> PathBuf {
    common::scratch("runner", name)
}

#[test]
fn generate_writes_a_dataset_that_dataset_info_reads() {
    let dir = scratch("generate");
    let null = dir.join("sphere.off");
    mesh_core::io::write_mesh(&mesh_core::shapes::icosphere(3, 20.0), &null).unwrap();
    let out_dir = dir.join("out");
    let v = json_of(
        runner()
            .args(["generate", "--id", "5", "--seed", "3", "--null"])
            .arg(&null)
            .arg("--out")
            .arg(&out_dir),
    );
    assert_eq!(v["shapes"], 45);
    assert_eq!(v["isometry"].as_array().unwrap().len(), 5);
    // Break one label file: dataset-info names it and lists the 44 others.
    std::fs::write(out_dir.join("0005.noise.1.labels"), "1\n2\n").unwrap();
    let v = json_of(runner().arg("dataset-info").arg(&out_dir));
    assert_eq!(v["pairs"].as_array().unwrap().len(), 44);
    let problems = v["problems"].as_array().unwrap();
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(
        problems[0]
            .as_str()
            .unwrap()
            .contains("0005.noise.1.labels")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn generate_zoo_writes_the_members_as_shapes_with_their_poses() {
    let dir = scratch("generate-zoo");
    let v = json_of(
        runner()
            .args([
                "generate",
                "--zoo",
                "--zoo-size",
                "2",
                "--vertices",
                "2000",
                "--out",
            ])
            .arg(&dir),
    );
    let zoo = v["zoo"].as_array().unwrap();
    assert_eq!(zoo.len(), 2);
    for (member, id) in zoo.iter().zip(["0001", "0002"]) {
        assert_eq!(member["id"], id);
        assert_eq!(member["shapes"], 45);
        assert_eq!(member["symmetry"], "mirror");
        assert_eq!(member["isometry"].as_array().unwrap().len(), 5);
        assert!(member["null"].as_str().unwrap().starts_with("zoo0"));
    }
    let info = json_of(runner().arg("dataset-info").arg(&dir));
    assert_eq!(info["pairs"].as_array().unwrap().len(), 90);
    assert_eq!(info["problems"].as_array().unwrap().len(), 0);
    let out = runner()
        .args(["generate", "--zoo", "--zoo-size", "0", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("--zoo-size"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn generate_refuses_unusable_nulls_in_one_line() {
    let dir = scratch("generate-bad");
    let out = runner()
        .args(["generate", "--id", "1", "--out"])
        .arg(&dir)
        .arg("--null")
        .arg(fixture("octahedron.off"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("octahedron.off") && err.contains("at least 400"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    // A null without mirror symmetry needs --asymmetric.
    let m = mesh_core::shapes::icosphere(3, 20.0);
    let p: Vec<_> = m
        .positions()
        .iter()
        .map(|q| {
            [
                q[0] + 0.5 * q[1],
                q[1] + 0.3 * q[2] + 0.02 * q[0] * q[0],
                q[2],
            ]
        })
        .collect();
    let skew = dir.join("skew.off");
    mesh_core::io::write_mesh(&m.with_positions(p).unwrap(), &skew).unwrap();
    let out = runner()
        .args(["generate", "--id", "1", "--out"])
        .arg(&dir)
        .arg("--null")
        .arg(&skew)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("skew.off") && err.contains("--asymmetric"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_default_dataset_is_generated_once_into_the_cache() {
    let cache = scratch("cache");
    let run = || json_of(runner().args(["default-dataset", "--cache"]).arg(&cache));
    let first = run();
    assert_eq!(first["generated"], true);
    let second = run();
    assert_eq!(second["generated"], false);
    assert_eq!(first["dir"], second["dir"]);
    let dir = PathBuf::from(first["dir"].as_str().unwrap());
    let v = json_of(runner().arg("dataset-info").arg(&dir));
    assert_eq!(v["pairs"].as_array().unwrap().len(), 135);
    assert!(v["problems"].as_array().unwrap().is_empty(), "{v}");
    assert_eq!(v["nulls"].as_array().unwrap().len(), 3);
    std::fs::remove_dir_all(&cache).unwrap();
}

#[test]
fn a_creature_and_its_poses_are_drawn_to_png() {
    let dir = scratch("render");
    let png = dir.join("biped.png");
    json_of(
        runner()
            .args(["render", "--creature", "biped", "--height", "64", "--out"])
            .arg(&png),
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let out = runner()
        .args(["generate", "--creature", "dragon", "--id", "1", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown creature `dragon`"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn real_labels_and_their_mirror_images_score_zero() {
    let Some(data) = test_kit::data_dir(env!("CARGO_MANIFEST_DIR")) else {
        return;
    };
    let shrec = data.join("shrec10");
    let dir = scratch("evaluate");
    let labels = shrec.join("0002.isometry.3.labels");
    let null = mesh_core::io::read_mesh(shrec.join("0002.null.0.off")).unwrap();
    let sym = dataset::layout::symmetry_of(&null).unwrap();
    let gt = mesh_core::io::read_labels(&labels, Some(null.n_vertices())).unwrap();
    let mirrored: Vec<u32> = gt.iter().map(|&g| sym[g as usize]).collect();
    let mirror_file = dir.join("mirrored.labels");
    mesh_core::io::save_labels(&mirrored, &mirror_file).unwrap();
    let shifted: Vec<u32> = gt
        .iter()
        .map(|&g| (g + 1000) % null.n_vertices() as u32)
        .collect();
    let shifted_file = dir.join("shifted.labels");
    mesh_core::io::save_labels(&shifted, &shifted_file).unwrap();
    let eval = |map: &std::path::Path| {
        json_of(
            runner()
                .args(["evaluate", "--pair", "0002.isometry.3", "--data"])
                .arg(&shrec)
                .arg("--map")
                .arg(map),
        )
    };
    let direct = eval(&labels);
    assert_eq!(
        format!("{:.2}", direct["score"]["d"].as_f64().unwrap()),
        "0.00"
    );
    assert_eq!(direct["score"]["symmetric"], false);
    // Every vertex, exactly (the isometry pairs share the null's vertices).
    assert_eq!(direct["score"]["m"], null.n_vertices());
    assert_eq!(direct["score"]["evaluation"]["kind"], "exact");
    assert_eq!(direct["score"]["evaluation"]["other_bounded"], true);
    let sym_score = eval(&mirror_file);
    assert_eq!(
        format!("{:.2}", sym_score["score"]["d"].as_f64().unwrap()),
        "0.00"
    );
    assert_eq!(sym_score["score"]["symmetric"], true);
    let bad = eval(&shifted_file);
    assert!(bad["score"]["d"].as_f64().unwrap() > 5.0, "{bad}");
    // Wrong almost everywhere on 25k vertices: past the exact measure's
    // budget, so estimated on a random sample, with its standard error.
    let how = &bad["score"]["evaluation"];
    assert_eq!(how["kind"], "estimated", "{how}");
    assert!(how["standard_error"].as_f64().unwrap() > 0.0, "{how}");
    // The farthest-point estimate of before, on request.
    let sampled = json_of(
        runner()
            .args([
                "evaluate",
                "--pair",
                "0002.isometry.3",
                "--eval-samples",
                "512",
                "--data",
            ])
            .arg(&shrec)
            .arg("--map")
            .arg(&labels),
    );
    assert_eq!(sampled["score"]["m"], 512);
    assert_eq!(sampled["score"]["evaluation"]["kind"], "sampled");
    // A map of the wrong length is refused in one line.
    std::fs::write(dir.join("short.labels"), "1\n2\n").unwrap();
    let out = runner()
        .args(["evaluate", "--pair", "0002.isometry.3", "--data"])
        .arg(&shrec)
        .arg("--map")
        .arg(dir.join("short.labels"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("short.labels:2:") && err.contains("2 points for the 25290 vertices of Y"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn match_writes_a_map_that_recovers_a_renumbered_copy() {
    let dir = scratch("match");
    // An irregular shape: the sampling class of a sphere.
    let null = dataset::NullShape::new("sphere", mesh_core::shapes::icosphere(4, 30.0)).unwrap();
    let key = dataset::PairKey {
        shape: 1,
        class: dataset::Class::Sampling,
        strength: 1,
    };
    let plan = dataset::Plan::new(&null, 1, 3).unwrap();
    let x = dataset::generate_one(&null, &key, &plan, None, 3)
        .unwrap()
        .mesh;
    let n = x.n_vertices();
    let order: Vec<u32> = (0..n as u32).rev().collect();
    let y = x.permuted(&order).unwrap();
    mesh_core::io::write_mesh(&x, dir.join("x.off")).unwrap();
    mesh_core::io::write_mesh(&y, dir.join("y.off")).unwrap();
    let v = json_of(
        runner()
            .arg("match")
            .arg(dir.join("x.off"))
            .arg(dir.join("y.off"))
            .args(["--method", "sm1", "--out"])
            .arg(dir.join("map.labels")),
    );
    assert_eq!(v["pairs"], n);
    let map = mesh_core::io::read_labels(dir.join("map.labels"), Some(n)).unwrap();
    let exact = map.iter().zip(&order).filter(|(a, b)| a == b).count();
    assert!(exact * 10 >= 9 * n, "{exact} of {n} recovered");
    let out = runner()
        .arg("match")
        .arg(dir.join("x.off"))
        .arg(dir.join("y.off"))
        .args(["--method", "sm9"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("unknown method `sm9`"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
