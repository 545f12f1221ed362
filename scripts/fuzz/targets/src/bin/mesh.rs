//! A mesh file: the first byte picks OFF, OBJ or PLY, the rest is the file.

use mesh_core::io::{Format, parse_mesh};
use std::path::Path;

fn main() {
    afl::fuzz!(|data: &[u8]| {
        let Some((&pick, file)) = data.split_first() else {
            return;
        };
        let format = [Format::Off, Format::Obj, Format::Ply][usize::from(pick % 3)];
        if let Err(e) = parse_mesh(Path::new("fuzzed"), format, file) {
            assert!(!e.to_string().contains('\n'), "{e}");
        }
    });
}
