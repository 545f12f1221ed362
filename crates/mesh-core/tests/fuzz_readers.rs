//! Property tests of the readers (OFF, OBJ, PLY ASCII and binary, labels):
//! on arbitrary bytes and on valid files damaged at random, a reader never
//! panics and never allocates from a header's counts beyond what the file
//! can hold; an error is one line naming the file. Bounded runs (a few
//! seconds each); the long runs are `scripts/fuzz/afl.sh`'s.

#![allow(clippy::unwrap_used)]

use mesh_core::io::{
    Format, PlyEncoding, parse_labels, parse_mesh, write_obj, write_off, write_ply,
};
use proptest::prelude::*;
use std::path::Path;

const PATH: &str = "fuzzed.mesh";

/// A small valid file of each format: a subdivided sphere.
fn seeds() -> Vec<(Format, Vec<u8>)> {
    let mesh = mesh_core::shapes::icosphere(1, 1.0);
    let mut off = Vec::new();
    write_off(&mesh, &mut off).unwrap();
    let mut obj = Vec::new();
    write_obj(&mesh, &mut obj).unwrap();
    let mut ascii = Vec::new();
    write_ply(&mesh, PlyEncoding::Ascii, &mut ascii).unwrap();
    let mut binary = Vec::new();
    write_ply(&mesh, PlyEncoding::BinaryLittleEndian, &mut binary).unwrap();
    let mut big = Vec::new();
    write_ply(&mesh, PlyEncoding::BinaryBigEndian, &mut big).unwrap();
    vec![
        (Format::Off, off),
        (Format::Obj, obj),
        (Format::Ply, ascii),
        (Format::Ply, binary),
        (Format::Ply, big),
    ]
}

/// One damage done to a file.
#[derive(Clone, Debug)]
enum Damage {
    /// Set the byte at a fraction of the length.
    Set(f64, u8),
    /// Cut the file at a fraction of its length.
    Truncate(f64),
    /// Insert bytes at a fraction of the length.
    Insert(f64, Vec<u8>),
    /// Replace a whitespace-separated token with one of the extreme ones.
    Token(f64, &'static str),
}

const EXTREME: [&str; 12] = [
    "-1",
    "0",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "4294967295",
    "4294967296",
    "18446744073709551616",
    "99999999999999999999",
    "3.5",
    "",
];

fn damage() -> impl Strategy<Value = Damage> {
    let at = 0.0..1.0f64;
    prop_oneof![
        (at.clone(), any::<u8>()).prop_map(|(a, b)| Damage::Set(a, b)),
        at.clone().prop_map(Damage::Truncate),
        (at.clone(), proptest::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(a, b)| Damage::Insert(a, b)),
        (at, proptest::sample::select(EXTREME.to_vec())).prop_map(|(a, t)| Damage::Token(a, t)),
    ]
}

fn apply(bytes: &mut Vec<u8>, d: &Damage) {
    let at = |f: f64, len: usize| ((f * len as f64) as usize).min(len);
    match d {
        Damage::Set(f, b) if !bytes.is_empty() => {
            let i = at(*f, bytes.len() - 1);
            bytes[i] = *b;
        }
        Damage::Set(..) => {}
        Damage::Truncate(f) => bytes.truncate(at(*f, bytes.len())),
        Damage::Insert(f, more) => {
            let i = at(*f, bytes.len());
            bytes.splice(i..i, more.iter().copied());
        }
        Damage::Token(f, token) => {
            // The token starting at or after the position.
            let mut i = at(*f, bytes.len());
            while i < bytes.len() && !bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            while i < bytes.len() && bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            let mut j = i;
            while j < bytes.len() && !bytes[j].is_ascii_whitespace() {
                j += 1;
            }
            bytes.splice(i..j, token.bytes());
        }
    }
}

/// An error of a reader: one line, naming the file.
fn check_error(e: &mesh_core::MeshError) {
    test_kit::assert_one_line_naming(e, PATH);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, ..ProptestConfig::default() })]

    #[test]
    fn damaged_files_are_read_or_refused_in_one_line(
        seed in 0..5usize,
        damages in proptest::collection::vec(damage(), 1..6),
    ) {
        let (format, mut bytes) = seeds().swap_remove(seed);
        for d in &damages {
            apply(&mut bytes, d);
        }
        if let Err(e) = parse_mesh(Path::new(PATH), format, &bytes) {
            check_error(&e);
        }
    }

    #[test]
    fn arbitrary_bytes_are_refused_in_one_line(
        format in proptest::sample::select(vec![Format::Off, Format::Obj, Format::Ply]),
        bytes in proptest::collection::vec(any::<u8>(), 0..400),
    ) {
        if let Err(e) = parse_mesh(Path::new(PATH), format, &bytes) {
            check_error(&e);
        }
    }

    #[test]
    fn labels_are_read_or_refused_in_one_line(
        lines in proptest::collection::vec(
            prop_oneof![
                (1..60u32).prop_map(|v| v.to_string()),
                proptest::sample::select(EXTREME.to_vec()).prop_map(String::from),
                "[ -~]{0,12}",
            ],
            0..40,
        ),
        targets in proptest::option::of(1..60usize),
    ) {
        let text = lines.join("\n");
        match parse_labels(Path::new(PATH), &text, targets) {
            Ok(labels) => {
                if let Some(n) = targets {
                    prop_assert!(labels.iter().all(|&l| (l as usize) < n));
                }
            }
            Err(e) => check_error(&e),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    /// Counts far beyond the file's size are refused before anything is
    /// allocated for them (an allocation of that size would abort the test).
    #[test]
    fn huge_counts_are_refused_before_allocating(
        vertices in 1u64..u64::MAX,
        faces in 1u64..u64::MAX,
    ) {
        prop_assume!(vertices > 1_000_000 || faces > 1_000_000);
        let off = format!("OFF\n{vertices} {faces} 0\n0 0 0\n");
        prop_assert!(parse_mesh(Path::new(PATH), Format::Off, off.as_bytes()).is_err());
        let ply = format!(
            "ply\nformat binary_little_endian 1.0\nelement vertex {vertices}\n\
             property float x\nproperty float y\nproperty float z\nelement face {faces}\n\
             property list uchar int vertex_indices\nend_header\n"
        );
        prop_assert!(parse_mesh(Path::new(PATH), Format::Ply, ply.as_bytes()).is_err());
    }
}
