//! # test-kit
//!
//! What the workspace's tests and benches share and the libraries must not
//! carry:
//!
//! - [`data_dir`]: the lookup of the reference data (`../shared/data`, or
//!   `SHREC10_DATA`), with a skip that shows in the test run's output (not
//!   only in a failed test's captured output) and that fails under CI, where
//!   the data must be present;
//! - [`contract`]: what every [`mesh_core::Matcher`] is held to: bad shapes
//!   give typed errors, a renumbered copy of a creature comes back, the real
//!   isometry pairs are scored (each method's tests set their own bounds);
//! - [`welds`]: two sheets folded together and welded by a tube, the
//!   smallest shape with a handle that the topology class would make;
//! - [`mod@bench`]: the method benches' harness, timing the preparation of a
//!   null and the match of one pair at about 25k vertices.

pub mod bench;
pub mod contract;
pub mod welds;

use std::io::Write;
use std::path::PathBuf;

/// The reference data directory for a test of the crate at `manifest_dir`
/// (`env!("CARGO_MANIFEST_DIR")`): `SHREC10_DATA` if set, else
/// `shared/data` beside the workspace root. `None` when absent, after a
/// line on the terminal saying the test is skipped; under CI (`CI` set and
/// not empty) absent data fails the test instead.
pub fn data_dir(manifest_dir: &str) -> Option<PathBuf> {
    let dir = match std::env::var_os("SHREC10_DATA") {
        Some(d) => PathBuf::from(d),
        None => workspace_root(manifest_dir)
            .join("..")
            .join("shared")
            .join("data"),
    };
    if dir.is_dir() {
        return Some(dir);
    }
    let ci = std::env::var_os("CI").is_some_and(|v| !v.is_empty());
    assert!(
        !ci,
        "CI is set but the reference data is missing at {} (set SHREC10_DATA)",
        dir.display()
    );
    // Written to the process's standard error, which the test harness does
    // not capture, so the skip shows beside the test's `ok`.
    let _ = writeln!(
        std::io::stderr(),
        "skipped: reference data not found at {} (set SHREC10_DATA to run this test)",
        dir.display()
    );
    None
}

/// An error message as the house wants it: one line, starting with the
/// file it is about.
pub fn assert_one_line_naming(error: &impl std::fmt::Display, path: &str) {
    let text = error.to_string();
    assert!(text.starts_with(path), "does not name the file: {text}");
    assert!(!text.contains('\n'), "more than one line: {text}");
}

/// The workspace root above `manifest_dir`: the directory holding
/// `Cargo.lock`.
fn workspace_root(manifest_dir: &str) -> PathBuf {
    let mut p = PathBuf::from(manifest_dir);
    while !p.join("Cargo.lock").exists() {
        if !p.pop() {
            return PathBuf::from(manifest_dir);
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_root_is_the_directory_holding_cargo_lock() {
        let root = workspace_root(env!("CARGO_MANIFEST_DIR"));
        assert!(root.join("Cargo.lock").is_file(), "{}", root.display());
        assert!(root.join("crates").join("test-kit").is_dir());
    }
}
