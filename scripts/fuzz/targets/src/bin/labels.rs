//! A labels file, range-checked against a shape of 50 vertices.

use std::path::Path;

fn main() {
    afl::fuzz!(|data: &[u8]| {
        let Ok(text) = std::str::from_utf8(data) else {
            return;
        };
        if let Ok(labels) = mesh_core::io::parse_labels(Path::new("fuzzed"), text, Some(50)) {
            assert!(labels.iter().all(|&l| l < 50));
        }
    });
}
