//! A dataset with every vertex moved by a tiny seeded displacement: the
//! stability check of the benchmark's methods. A method whose records move
//! when its input moves by nine orders of magnitude less than the shape's
//! size decides on noise (rounding, the instruction set) rather than on
//! the shape.
//!
//! Each coordinate of every vertex moves by an independent uniform amount
//! in `[-s, s]`, `s = scale * h` with `h` the mesh's mean edge length; the
//! random stream of a file is seeded by the seed and the file's name, so a
//! file's copy does not depend on which other files are copied. Vertex
//! and face order are kept: labels and symmetry maps stay valid and are
//! copied as they are.

use crate::error::{DatasetError, Result};
use mesh_core::TriMesh;
use mesh_core::io::{Format, read_mesh, write_mesh};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// `mesh` with each coordinate moved by a uniform amount in `[-s, s]`,
/// `s = scale * mean edge length`, from the stream seeded by `seed`.
pub fn jittered(mesh: &TriMesh, scale: f64, seed: u64) -> Result<TriMesh> {
    if !(scale.is_finite() && scale >= 0.0) {
        return Err(DatasetError::InvalidParameter {
            name: "scale",
            reason: format!("{scale} is not a finite non-negative number"),
        });
    }
    let s = scale * mesh.mean_edge_length();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let positions = mesh
        .positions()
        .iter()
        .map(|p| p.map(|x| x + rng.random_range(-1.0..=1.0) * s))
        .collect();
    Ok(mesh.with_positions(positions)?)
}

/// The seed of the file `name` under `seed` (FNV-1a of the name, mixed in).
fn file_seed(seed: u64, name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ seed;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// What [`copy_jittered`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Copied {
    /// Meshes written jittered.
    pub meshes: usize,
    /// Other files copied as they are.
    pub others: usize,
}

/// Copy the files of the directory `from` into `to` (created if needed),
/// every mesh (OFF, OBJ, PLY) [`jittered`] by `scale` under its own seed,
/// every other file as it is. Subdirectories are not copied.
pub fn copy_jittered(from: &Path, to: &Path, scale: f64, seed: u64) -> Result<Copied> {
    let io_error = |file: &Path, e: std::io::Error| DatasetError::Unusable {
        file: file.to_path_buf(),
        reason: e.to_string(),
    };
    if to.exists() && from.canonicalize().ok() == to.canonicalize().ok() {
        return Err(DatasetError::InvalidParameter {
            name: "out",
            reason: format!("{} is the dataset itself", to.display()),
        });
    }
    std::fs::create_dir_all(to).map_err(|e| io_error(to, e))?;
    let mut entries: Vec<_> = std::fs::read_dir(from)
        .map_err(|e| io_error(from, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    entries.sort();
    let mut copied = Copied::default();
    for path in entries {
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let target = to.join(name);
        if Format::from_path(&path).is_some() {
            let mesh = read_mesh(&path)?;
            write_mesh(&jittered(&mesh, scale, file_seed(seed, name))?, &target)?;
            copied.meshes += 1;
        } else {
            std::fs::copy(&path, &target).map_err(|e| io_error(&path, e))?;
            copied.others += 1;
        }
    }
    Ok(copied)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;

    #[test]
    fn every_coordinate_moves_by_at_most_the_scale_and_the_seed_fixes_how() {
        let mesh = shapes::icosphere(3, 2.0);
        let h = mesh.mean_edge_length();
        let a = jittered(&mesh, 1e-9, 7).unwrap();
        let b = jittered(&mesh, 1e-9, 7).unwrap();
        let c = jittered(&mesh, 1e-9, 8).unwrap();
        assert_eq!(a.positions(), b.positions());
        assert_ne!(a.positions(), c.positions());
        assert_eq!(a.faces(), mesh.faces());
        let moves: Vec<f64> = a
            .positions()
            .iter()
            .zip(mesh.positions())
            .flat_map(|(p, q)| (0..3).map(move |i| (p[i] - q[i]).abs()))
            .collect();
        let largest = moves.iter().copied().fold(0.0, f64::max);
        assert!(largest <= 1e-9 * h * (1.0 + 1e-6), "{largest} against {h}");
        // Uniform in [-s, s]: the mean move is about s / 2.
        let mean = moves.iter().sum::<f64>() / moves.len() as f64;
        assert!((mean / (1e-9 * h) - 0.5).abs() < 0.05, "{mean}");
        assert!(jittered(&mesh, f64::NAN, 1).is_err());
    }

    #[test]
    fn a_copied_dataset_keeps_its_other_files_and_moves_its_meshes() {
        let dir = std::env::temp_dir().join(format!("jitter-test-{}", std::process::id()));
        let (from, to) = (dir.join("from"), dir.join("to"));
        std::fs::create_dir_all(&from).unwrap();
        let mesh = shapes::icosphere(2, 1.0);
        write_mesh(&mesh, from.join("0001.null.0.off")).unwrap();
        std::fs::write(from.join("0001.null.0.sym"), "1\n2\n").unwrap();
        let copied = copy_jittered(&from, &to, 1e-6, 1).unwrap();
        assert_eq!(
            copied,
            Copied {
                meshes: 1,
                others: 1
            }
        );
        assert_eq!(
            std::fs::read(to.join("0001.null.0.sym")).unwrap(),
            b"1\n2\n"
        );
        let moved = read_mesh(to.join("0001.null.0.off")).unwrap();
        assert_ne!(moved.positions(), mesh.positions());
        assert_eq!(
            moved.positions(),
            jittered(&mesh, 1e-6, file_seed(1, "0001.null.0.off"))
                .unwrap()
                .positions()
        );
        assert!(copy_jittered(&from, &from, 1e-6, 1).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
