//! Wavefront OBJ through `tobj`: faces triangulated, positions only (texture and
//! normal indices are ignored so that seams do not split vertices). Models of one
//! file are merged into one mesh; a position repeated exactly across models is
//! welded back into one vertex.

use crate::error::{MeshError, Result};
use crate::geometry::Vec3;
use crate::mesh::TriMesh;
use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

/// Parse OBJ bytes; `path` names the file in error messages. Material libraries
/// are not loaded.
pub fn parse_obj(path: &Path, bytes: &[u8]) -> Result<TriMesh> {
    let text = super::off::as_text(path, bytes)?;
    let opts = tobj::LoadOptions {
        single_index: false,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::BufReader::new(text.as_bytes());
    let (models, _) =
        tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::GenericFailure)).map_err(
            |e| MeshError::Parse {
                path: path.to_path_buf(),
                line: 0,
                reason: format!("OBJ: {e}"),
            },
        )?;
    let mut positions: Vec<Vec3> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut seen: HashMap<[u64; 3], u32> = HashMap::new();
    for model in &models {
        let m = &model.mesh;
        if m.positions.len() % 3 != 0 || m.indices.len() % 3 != 0 {
            return Err(MeshError::Parse {
                path: path.to_path_buf(),
                line: 0,
                reason: format!("OBJ model `{}` is not a triangle mesh", model.name),
            });
        }
        let local: Vec<u32> = m
            .positions
            .chunks_exact(3)
            .map(|c| {
                let p = [c[0], c[1], c[2]];
                let key = p.map(f64::to_bits);
                *seen.entry(key).or_insert_with(|| {
                    positions.push(p);
                    (positions.len() - 1) as u32
                })
            })
            .collect();
        for t in m.indices.chunks_exact(3) {
            let mut tri = [0u32; 3];
            for k in 0..3 {
                tri[k] = *local.get(t[k] as usize).ok_or_else(|| MeshError::Parse {
                    path: path.to_path_buf(),
                    line: 0,
                    reason: format!("OBJ face index {} out of range", t[k] as u64 + 1),
                })?;
            }
            faces.push(tri);
        }
    }
    TriMesh::new(positions, faces).map_err(|e| e.in_file(path))
}

/// Write OBJ (`v x y z`, `f i j k` with 1-based indices), 17 significant digits.
pub fn write_obj(mesh: &TriMesh, out: &mut impl Write) -> std::io::Result<()> {
    for p in mesh.positions() {
        writeln!(out, "v {:?} {:?} {:?}", p[0], p[1], p[2])?;
    }
    for t in mesh.faces() {
        writeln!(out, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
    }
    Ok(())
}
