//! Property tests of the benchmark's readers: correspondence files (every
//! format, checked against the meshes they map) and stored records. On
//! arbitrary and damaged input they never panic; an error is one line
//! naming the file. Bounded runs; the long runs are `scripts/fuzz/afl.sh`'s.

#![allow(clippy::unwrap_used)]

use benchmark::mapfile::{MapFormat, parse_map_file};
use benchmark::sweep::RecordStore;
use proptest::prelude::*;
use std::path::Path;

const PATH: &str = "fuzzed.map";

/// One token of a map line: ids in and out of range, face points, junk.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        (0..20u32).prop_map(|v| v.to_string()),
        (0..20u32).prop_map(|f| format!("f{f}")),
        (-2.0..2.0f64).prop_map(|b| format!("{b}")),
        proptest::sample::select(vec![
            "-1",
            "nan",
            "inf",
            "1e308",
            "4294967296",
            "1.5",
            "f",
            "#",
            "# map_format: dense0",
            "# map_format: surface",
            "# map_format: nonsense",
            "\u{feff}",
        ])
        .prop_map(String::from),
        "[ -~]{0,6}",
    ]
}

fn map_text() -> impl Strategy<Value = String> {
    proptest::collection::vec(proptest::collection::vec(token(), 0..6), 0..24).prop_map(|lines| {
        lines
            .into_iter()
            .map(|l| l.join(" "))
            .collect::<Vec<_>>()
            .join("\n")
    })
}

fn check_error(e: &benchmark::BenchError) {
    test_kit::assert_one_line_naming(e, PATH);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, ..ProptestConfig::default() })]

    #[test]
    fn map_files_are_read_and_checked_or_refused_in_one_line(
        text in map_text(),
        format in proptest::option::of(proptest::sample::select(MapFormat::ALL.to_vec())),
    ) {
        // Y and X: the icosahedron (12 vertices, 20 faces) and a tetrahedron.
        let y = mesh_core::shapes::icosphere(0, 1.0);
        let x = mesh_core::shapes::tetrahedron();
        match parse_map_file(Path::new(PATH), &text, format) {
            Ok(map) => {
                if let Err(e) = map.check(&y, &x) {
                    check_error(&e);
                } else {
                    // What passes the check is a valid correspondence.
                    prop_assert!(map.correspondence.validate(&y, &x).is_ok());
                }
            }
            Err(e) => check_error(&e),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// A record file of any content is read, or named as unreadable; never
    /// taken for another run's record.
    #[test]
    fn record_files_are_read_or_named(
        text in prop_oneof![
            "[ -~]{0,80}",
            Just(r#"{"method":"sm1","pair":"0001.noise.1","status":"ok","seconds":1}"#.to_string()),
            Just(r#"{"method":"sm2","pair":"0001.noise.1","status":"failed","seconds":1}"#.to_string()),
            Just(r#"{"method":"sm1","pair":"0001.noise.1","status":"bogus","seconds":1}"#.to_string()),
        ],
    ) {
        let dir = std::env::temp_dir().join(format!("fuzz-records-{}", std::process::id()));
        let store = RecordStore::create(&dir).unwrap();
        let path = store.record_path("sm1", "0001.noise.1").unwrap();
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &text).unwrap();
        match store.read_checked("sm1", "0001.noise.1") {
            Ok(Some(r)) => {
                prop_assert_eq!(r.method, "sm1");
                prop_assert_eq!(r.pair, "0001.noise.1");
            }
            Ok(None) => prop_assert!(false, "a present file read as absent"),
            Err(e) => {
                let line = e.to_string();
                prop_assert!(line.contains("0001.noise.1.json") && !line.contains('\n'), "{}", line);
            }
        }
    }
}
