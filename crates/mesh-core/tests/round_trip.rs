//! Writing and reading back OFF, OBJ, PLY (ASCII and binary) and labels.

use mesh_core::io::{self, Format, PlyEncoding};
use mesh_core::shapes;
use std::path::Path;

fn wobbly_sphere() -> mesh_core::TriMesh {
    let m = shapes::icosphere(2, 1.5);
    let p = m
        .positions()
        .iter()
        .enumerate()
        .map(|(i, q)| {
            [
                q[0] + 1e-3 * (i as f64).sin(),
                q[1] * 1.000_000_1,
                q[2] - 0.1,
            ]
        })
        .collect();
    m.with_positions(p).expect("same vertex count")
}

#[test]
fn off_obj_ply_round_trips_are_exact() {
    let m = wobbly_sphere();
    let path = Path::new("mem");
    let mut buf = Vec::new();
    io::write_off(&m, &mut buf).unwrap();
    assert_eq!(io::parse_mesh(path, Format::Off, &buf).unwrap(), m);
    buf.clear();
    io::write_obj(&m, &mut buf).unwrap();
    assert_eq!(io::parse_mesh(path, Format::Obj, &buf).unwrap(), m);
    for enc in [
        PlyEncoding::Ascii,
        PlyEncoding::BinaryLittleEndian,
        PlyEncoding::BinaryBigEndian,
    ] {
        buf.clear();
        io::write_ply(&m, enc, &mut buf).unwrap();
        let back = io::parse_mesh(path, Format::Ply, &buf).unwrap();
        if enc == PlyEncoding::Ascii {
            // ASCII PLY prints doubles with Rust's shortest round-trip form.
            for (a, b) in back.positions().iter().zip(m.positions()) {
                for k in 0..3 {
                    assert!(
                        (a[k] - b[k]).abs() <= 1e-12 * b[k].abs().max(1.0),
                        "{enc:?}"
                    );
                }
            }
            assert_eq!(back.faces(), m.faces());
        } else {
            assert_eq!(back, m, "{enc:?}");
        }
    }
}

#[test]
fn files_round_trip_through_disk_atomically() {
    let dir = std::env::temp_dir().join(format!("mesh-core-rt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let m = wobbly_sphere();
    for name in ["a.off", "a.obj", "a.ply", "A.OFF"] {
        let p = dir.join(name);
        io::write_mesh(&m, &p).unwrap();
        assert_eq!(io::read_mesh(&p).unwrap(), m, "{name}");
    }
    let labels: Vec<u32> = (0..m.n_vertices() as u32).rev().collect();
    io::save_labels(&labels, dir.join("a.labels")).unwrap();
    assert_eq!(
        io::read_labels(dir.join("a.labels"), Some(m.n_vertices())).unwrap(),
        labels
    );
    // No temporary files left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains(".tmp")
        })
        .collect();
    assert!(leftovers.is_empty());
    assert!(matches!(
        io::write_mesh(&m, dir.join("a.stl")),
        Err(mesh_core::MeshError::UnknownFormat { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn obj_groups_share_vertices_and_quads_are_split() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ng a\nf 1 2 3\ng b\nf 2 4 3\n";
    let m = io::parse_mesh(Path::new("g.obj"), Format::Obj, text.as_bytes()).unwrap();
    assert_eq!(m.n_vertices(), 4);
    assert_eq!(m.topology().n_components(), 1);
    let quads = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1 4/1/1\n";
    let m = io::parse_mesh(Path::new("q.obj"), Format::Obj, quads.as_bytes()).unwrap();
    assert_eq!((m.n_vertices(), m.n_faces()), (4, 2));
}
