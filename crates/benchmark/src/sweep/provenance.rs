//! What produced a record: the pair's files, the measure, the method with
//! its parameters and the program. `--resume` reuses a record only when
//! all four are what the resumed sweep would use.

use super::shard::Fnv1a;
use serde::{Deserialize, Serialize};
use std::io::Read;
use std::path::Path;

/// The settings a record was made under.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// Digest of the files the run read: the null's mesh and symmetry map,
    /// the pair's mesh and labels (FNV-1a, 64 bits, hexadecimal).
    pub data: String,
    /// The measure: vertices scored and geodesic engine.
    pub measure: String,
    /// The method and its parameters, as the catalog built it.
    pub method: String,
    /// The program that ran it (`benchmark VERSION`).
    pub program: String,
}

impl Provenance {
    /// What differs between `self` (a stored record's) and `now` (the
    /// sweep's): the first field that does, with both values.
    pub fn difference(&self, now: &Provenance) -> Option<String> {
        let fields = [
            ("dataset files", &self.data, &now.data),
            ("measure", &self.measure, &now.measure),
            ("method", &self.method, &now.method),
            ("program", &self.program, &now.program),
        ];
        fields
            .into_iter()
            .find(|(_, then, now)| then != now)
            .map(|(what, then, now)| format!("{what} `{then}` then, `{now}` now"))
    }
}

/// The program as records name it, with the SIMD kernels it ran on
/// (`benchmark 0.1.0 (x86-64-v4 kernels)`; `scripts/build-portable.sh`'s
/// build adds `, portable build`).
pub fn program() -> String {
    format!(
        "benchmark {} ({} kernels{})",
        env!("CARGO_PKG_VERSION"),
        mesh_core::spectral::simd_kernels(),
        if mesh_core::spectral::PORTABLE_BUILD {
            ", portable build"
        } else {
            ""
        }
    )
}

/// The digest of `files` in order: each file's name and its own digest
/// from `of_file` ([`file_digest`], or a cache of it: a null's files are
/// read once for all its pairs).
pub(crate) fn digest_with<'p>(
    files: impl IntoIterator<Item = &'p Path>,
    of_file: &mut dyn FnMut(&Path) -> u64,
) -> String {
    let mut hash = Fnv1a::new();
    for path in files {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default();
        hash.write(name.as_bytes());
        hash.write(&[0]);
        hash.write(&of_file(path).to_le_bytes());
    }
    format!("{:016x}", hash.finish())
}

/// One file's digest: its bytes and length, or the kind of error reading it
/// (the run then fails on the file, and is recorded so).
pub(crate) fn file_digest(path: &Path) -> u64 {
    let mut hash = Fnv1a::new();
    let mut buffer = vec![0u8; 1 << 16];
    let read = std::fs::File::open(path).and_then(|mut f| {
        let mut length = 0u64;
        loop {
            let n = f.read(&mut buffer)?;
            if n == 0 {
                return Ok(length);
            }
            hash.write(&buffer[..n]);
            length += n as u64;
        }
    });
    match read {
        Ok(length) => hash.write(&length.to_le_bytes()),
        Err(e) => hash.write(format!("unreadable: {:?}", e.kind()).as_bytes()),
    }
    hash.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn files_digest(files: [&Path; 2]) -> String {
        digest_with(files, &mut file_digest)
    }

    #[test]
    fn the_digest_changes_with_a_byte_and_with_the_order_of_files() {
        let dir = std::env::temp_dir().join(format!("provenance-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("a.off"), dir.join("b.labels"));
        std::fs::write(&a, "OFF\n3 1 0\n").unwrap();
        std::fs::write(&b, "1\n2\n3\n").unwrap();
        let first = files_digest([a.as_path(), b.as_path()]);
        assert_eq!(first, files_digest([a.as_path(), b.as_path()]));
        assert_ne!(first, files_digest([b.as_path(), a.as_path()]));
        std::fs::write(&b, "1\n2\n4\n").unwrap();
        assert_ne!(first, files_digest([a.as_path(), b.as_path()]));
        let missing = digest_with([dir.join("none.off").as_path()], &mut file_digest);
        assert_eq!(missing.len(), 16);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_first_difference_is_named_with_both_values() {
        let then = Provenance {
            data: "00aa".into(),
            measure: "all fmm".into(),
            method: "fm {}".into(),
            program: program(),
        };
        assert_eq!(then.difference(&then.clone()), None);
        let now = Provenance {
            measure: "1000 fmm".into(),
            ..then.clone()
        };
        assert_eq!(
            then.difference(&now).unwrap(),
            "measure `all fmm` then, `1000 fmm` now"
        );
    }
}
