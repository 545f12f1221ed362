//! Reading and writing meshes and label files.
//!
//! [`read_mesh`] picks the format from the extension (`.off`, `.obj`, `.ply`,
//! case-insensitive). Every error names the file, and where the format has lines,
//! the line and what was expected.

mod excerpt;
mod labels;
mod obj;
mod off;
mod output;
mod ply;

pub use excerpt::{EXCERPT_BYTES, MESSAGE_BYTES, bounded, excerpt, message};
pub use labels::{parse_labels, write_labels};
pub use obj::{parse_obj, write_obj};
pub use off::{off_counts, parse_off, write_off};
pub use output::{Output, OutputKind, OutputProblem, Sink, write_output};
pub use ply::{PlyEncoding, parse_ply, write_ply};

use crate::error::{MeshError, Result};
use crate::mesh::TriMesh;
use std::path::Path;

/// Mesh file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Object File Format.
    Off,
    /// Wavefront OBJ.
    Obj,
    /// Stanford PLY.
    Ply,
}

impl Format {
    /// The format named by a path's extension.
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "off" => Some(Format::Off),
            "obj" => Some(Format::Obj),
            "ply" => Some(Format::Ply),
            _ => None,
        }
    }
}

fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Read a mesh, choosing the format from the file extension.
pub fn read_mesh(path: impl AsRef<Path>) -> Result<TriMesh> {
    let path = path.as_ref();
    let format = Format::from_path(path).ok_or_else(|| MeshError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    let bytes = read_bytes(path)?;
    parse_mesh(path, format, &bytes)
}

/// Parse a mesh held in memory; `path` names it in error messages.
pub fn parse_mesh(path: &Path, format: Format, bytes: &[u8]) -> Result<TriMesh> {
    match format {
        Format::Off => parse_off(path, off::as_text(path, bytes)?),
        Format::Obj => parse_obj(path, bytes),
        Format::Ply => parse_ply(path, bytes),
    }
}

/// Write a mesh, choosing the format from the file extension (binary little-endian
/// for PLY). The file is written to a temporary name and renamed, so a reader never
/// sees a half-written mesh.
pub fn write_mesh(mesh: &TriMesh, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    let format = Format::from_path(path).ok_or_else(|| MeshError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    write_output(path, |w| match format {
        Format::Off => write_off(mesh, w),
        Format::Obj => write_obj(mesh, w),
        Format::Ply => write_ply(mesh, PlyEncoding::BinaryLittleEndian, w),
    })
}

/// Read a labels file: 0-based indices into a shape of `targets` vertices (when
/// given, every index is range-checked).
pub fn read_labels(path: impl AsRef<Path>, targets: Option<usize>) -> Result<Vec<u32>> {
    let path = path.as_ref();
    let bytes = read_bytes(path)?;
    parse_labels(path, off::as_text(path, &bytes)?, targets)
}

/// Write 0-based indices as a 1-based labels file, atomically.
pub fn save_labels(labels: &[u32], path: impl AsRef<Path>) -> Result<()> {
    write_output(path.as_ref(), |w| write_labels(labels, w))
}
