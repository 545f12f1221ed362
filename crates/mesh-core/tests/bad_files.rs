//! Every file in `fixtures/bad` gives an error that names it, and never a panic.

use std::path::PathBuf;

fn bad_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/bad")
}

#[test]
fn every_malformed_file_is_refused_with_its_name() {
    let mut checked = 0;
    let mut entries: Vec<_> = std::fs::read_dir(bad_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e != "md"))
        .collect();
    entries.sort();
    for path in entries {
        let p = path.clone();
        let outcome = std::panic::catch_unwind(move || {
            if p.extension().is_some_and(|e| e == "labels") {
                mesh_core::io::read_labels(&p, Some(3))
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            } else {
                mesh_core::io::read_mesh(&p)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            }
        });
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        match outcome {
            Err(_) => panic!("{name}: the reader panicked"),
            Ok(Ok(())) => panic!("{name}: accepted a malformed file"),
            Ok(Err(msg)) => {
                assert!(
                    msg.contains(&name),
                    "{name}: message does not name the file: {msg}"
                );
                assert!(
                    !msg.contains('\n'),
                    "{name}: message is not one line: {msg}"
                );
            }
        }
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} malformed files");
}

#[test]
fn line_based_errors_carry_the_line() {
    let e = mesh_core::io::read_mesh(bad_dir().join("index_out_of_range.off")).unwrap_err();
    assert!(e.to_string().contains("index_out_of_range.off:6:"), "{e}");
    let e = mesh_core::io::read_labels(bad_dir().join("fractional.labels"), Some(3)).unwrap_err();
    assert!(e.to_string().contains("fractional.labels:2:"), "{e}");
    let e = mesh_core::io::read_mesh(bad_dir().join("truncated_faces.off")).unwrap_err();
    assert!(
        e.to_string().contains("file ends after 1 of 2 faces"),
        "{e}"
    );
}
