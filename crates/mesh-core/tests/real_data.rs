//! Checks on the real SHREC'10 and TOSCA files of `../shared/data`; each test
//! skips with a message when the data is absent.

use mesh_core::io;
use mesh_core::symmetry::{Axis, mirror_map};

fn data() -> Option<std::path::PathBuf> {
    test_kit::data_dir(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_real_mesh_parses_with_the_right_counts() {
    let Some(d) = data() else { return };
    let cases: Vec<(String, usize, usize)> = ["0002", "0003"]
        .iter()
        .flat_map(|id| {
            let (nv, nf) = if *id == "0002" {
                (25_290, 50_528)
            } else {
                (19_248, 38_492)
            };
            std::iter::once(format!("shrec10/{id}.null.0.off"))
                .chain((1..=5).map(move |k| format!("shrec10/{id}.isometry.{k}.off")))
                .map(move |f| (f, nv, nf))
        })
        .collect();
    for (f, nv, nf) in cases {
        let m = io::read_mesh(d.join(&f)).unwrap();
        assert_eq!((m.n_vertices(), m.n_faces()), (nv, nf), "{f}");
        let t = m.topology();
        assert_eq!(t.n_components(), 1, "{f}");
        assert!(t.manifold().is_manifold(), "{f}");
    }
    for pose in [0, 1, 6, 10, 11, 12, 13] {
        let f = format!("tosca/david{pose}.off");
        let m = io::read_mesh(d.join(&f)).unwrap();
        assert_eq!(m.n_vertices(), 52_565, "{f}");
    }
}

#[test]
fn every_label_file_parses_against_its_null() {
    let Some(d) = data() else { return };
    let nulls = [("0001", 52_565usize), ("0002", 25_290), ("0003", 19_248)];
    let mut count = 0;
    for entry in std::fs::read_dir(d.join("shrec10")).unwrap() {
        let p = entry.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if !name.ends_with(".labels") {
            continue;
        }
        let (_, n) = nulls.iter().find(|(id, _)| name.starts_with(id)).unwrap();
        let l = io::read_labels(&p, Some(*n)).unwrap();
        assert!(!l.is_empty());
        if name.contains(".isometry.") || name.contains(".noise.") {
            assert_eq!(l.len(), *n, "{name}");
        }
        count += 1;
    }
    assert_eq!(count, 135);
}

#[test]
fn dog0_mirror_map_is_a_bijective_involution() {
    let Some(d) = data() else { return };
    let m = io::read_mesh(d.join("shrec10/0002.null.0.off")).unwrap();
    let mm = mirror_map(&m, Some(Axis::X), 0.99).unwrap();
    assert_eq!(mm.report.involution_fraction, 1.0);
    assert!(mm.report.bijective);
    assert!(mm.report.max_residual < 1e-3, "{:?}", mm.report);
    for (v, &w) in mm.map.iter().enumerate() {
        assert_eq!(mm.map[w as usize] as usize, v);
    }
    // With the axis left open, x is found.
    assert_eq!(mirror_map(&m, None, 0.99).unwrap().report.axis, Axis::X);
    // david0 is symmetric only up to about an edge length: about 97% exact twins.
    let david = io::read_mesh(d.join("tosca/david0.off")).unwrap();
    let r = mirror_map(&david, Some(Axis::X), 0.9).unwrap().report;
    assert!(
        r.involution_fraction > 0.9 && r.involution_fraction < 1.0,
        "{r:?}"
    );
}
