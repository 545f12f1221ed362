//! A correspondence file, parsed and checked against the meshes it maps.

use benchmark::mapfile::parse_map_file;
use std::path::Path;

fn main() {
    let (y, x) = (fuzz_targets::y_mesh(), fuzz_targets::x_mesh());
    afl::fuzz!(|data: &[u8]| {
        let Ok(text) = std::str::from_utf8(data) else {
            return;
        };
        if let Ok(map) = parse_map_file(Path::new("fuzzed"), text, None) {
            if map.check(&y, &x).is_ok() {
                assert!(map.correspondence.validate(&y, &x).is_ok());
            }
        }
    });
}
