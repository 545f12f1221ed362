//! Reading datasets: a generated one read back, a damaged one reported file by
//! file, and the surviving real SHREC'10 data read as it is.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use dataset::layout::symmetry_of;
use dataset::{Class, Dataset, NullShape, PairKey, generate, write_shape};
use mesh_core::shapes;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dataset-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A generated shape 0004 (a sphere) written into `dir`.
fn write_sphere(dir: &Path) -> Vec<dataset::Transformed> {
    let null = NullShape::new("sphere", shapes::icosphere(3, 30.0)).unwrap();
    let sym = symmetry_of(&null.mesh).unwrap();
    let out = generate(&null, 4, None, 8).unwrap();
    write_shape(dir, 4, &null.mesh, &sym, &out).unwrap();
    out
}

#[test]
fn a_written_dataset_reads_back() {
    let dir = scratch("roundtrip");
    let out = write_sphere(&dir);
    let d = Dataset::open(&dir).unwrap();
    assert!(d.problems().is_empty(), "{:?}", d.problems());
    assert_eq!(d.pairs().len(), 45);
    for t in &out {
        let p = d.load(&t.key).unwrap();
        assert_eq!(p.labels, t.labels, "{}", t.key);
        assert_eq!(p.mesh.faces(), t.mesh.faces(), "{}", t.key);
        let err = p
            .mesh
            .positions()
            .iter()
            .zip(t.mesh.positions())
            .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        assert!(err < 1e-6, "{}: positions differ by {err}", t.key);
    }
    // The symmetry map: an involution, read back from the .sym file.
    let sym = d.symmetry(4).unwrap();
    assert!(
        sym.iter()
            .enumerate()
            .all(|(v, &s)| sym[s as usize] == v as u32)
    );
    // Without the file, the mirror map of the null stands in for it.
    std::fs::remove_file(dir.join("0004.null.0.sym")).unwrap();
    let d = Dataset::open(&dir).unwrap();
    assert_eq!(d.symmetry(4).unwrap(), sym);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn damaged_files_are_reported_one_by_one_and_the_rest_loads() {
    let dir = scratch("damaged");
    write_sphere(&dir);
    let key = |class, strength| PairKey {
        shape: 4,
        class,
        strength,
    };
    // A missing mesh, a missing label file, labels of the wrong length, an
    // out-of-range label, a truncated header and a file with a bad strength.
    std::fs::remove_file(dir.join("0004.noise.2.off")).unwrap();
    std::fs::remove_file(dir.join("0004.scale.5.labels")).unwrap();
    let short = std::fs::read_to_string(dir.join("0004.holes.1.labels")).unwrap();
    let short: Vec<&str> = short.lines().skip(1).collect();
    std::fs::write(dir.join("0004.holes.1.labels"), short.join("\n")).unwrap();
    let mut lines: Vec<String> = std::fs::read_to_string(dir.join("0004.isometry.3.labels"))
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    lines[10] = "999999".into();
    std::fs::write(dir.join("0004.isometry.3.labels"), lines.join("\n")).unwrap();
    std::fs::write(dir.join("0004.sampling.4.off"), "OFF\n").unwrap();
    std::fs::write(dir.join("0004.noise.7.off"), "OFF\n3 1 0\n").unwrap();
    let d = Dataset::open(&dir).unwrap();
    let problems: Vec<String> = d
        .problems()
        .iter()
        .map(|p| {
            format!(
                "{}: {}",
                p.file.file_name().unwrap().to_string_lossy(),
                p.reason
            )
        })
        .collect();
    let expect = [
        ("0004.noise.2.off", "missing"),
        ("0004.scale.5.labels", "missing"),
        ("0004.holes.1.labels", "labels for a mesh of"),
        (
            "0004.isometry.3.labels",
            "line 11: index 999999 out of range",
        ),
        ("0004.sampling.4.off", "counts"),
        ("0004.noise.7.off", "strength `7`"),
    ];
    for (file, reason) in expect {
        assert!(
            problems
                .iter()
                .any(|p| p.starts_with(file) && p.contains(reason)),
            "no problem `{reason}` for {file}: {problems:#?}"
        );
    }
    assert_eq!(problems.len(), expect.len(), "{problems:#?}");
    assert_eq!(d.pairs().len(), 45 - 5);
    assert!(d.load(&key(Class::Noise, 3)).is_ok());
    let e = d.load(&key(Class::Noise, 2)).unwrap_err().to_string();
    assert!(e.contains("0004.noise.2.off"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_null_without_symmetry_or_sym_file_is_an_error() {
    let dir = scratch("asymmetric");
    let m = shapes::icosphere(3, 30.0);
    // Shear and bulge the sphere so that no coordinate plane mirrors it.
    let p: Vec<_> = m
        .positions()
        .iter()
        .map(|q| {
            [
                q[0] + 0.4 * q[1] + 0.01 * q[2] * q[2],
                q[1] + 0.3 * q[2],
                q[2] + 0.002 * q[0] * q[1],
            ]
        })
        .collect();
    let m = m.with_positions(p).unwrap();
    assert!(symmetry_of(&m).is_err());
    mesh_core::io::write_mesh(&m, dir.join("0009.null.0.off")).unwrap();
    let d = Dataset::open(&dir).unwrap();
    let e = d.symmetry(9).unwrap_err().to_string();
    assert!(
        e.contains("0009.null.0.sym") && e.contains("not mirror-symmetric"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_surviving_real_data_reads_as_it_is() {
    let Some(data) = test_kit::data_dir(env!("CARGO_MANIFEST_DIR")) else {
        return;
    };
    let d = Dataset::open(data.join("shrec10")).unwrap();
    // Meshes survive for the isometry class of shapes 0002 and 0003 only.
    let pairs: Vec<String> = d.pairs().iter().map(|p| p.key.stem()).collect();
    assert_eq!(pairs.len(), 10, "{pairs:?}");
    assert!(pairs.iter().all(|p| p.contains(".isometry.")));
    // Every other label file is reported as lacking its mesh or its null.
    assert_eq!(d.problems().len(), 125, "{:#?}", &d.problems()[..5]);
    let p = d
        .load(&PairKey {
            shape: 2,
            class: Class::Isometry,
            strength: 3,
        })
        .unwrap();
    assert_eq!(p.mesh.n_vertices(), 25290);
    // No .sym in the real data: the dog's mirror map is exact.
    let sym = d.symmetry(2).unwrap();
    assert!(
        sym.iter()
            .enumerate()
            .all(|(v, &s)| sym[s as usize] == v as u32)
    );
    assert!(
        sym.iter()
            .enumerate()
            .filter(|(v, s)| **s != *v as u32)
            .count()
            > 20000
    );
}
