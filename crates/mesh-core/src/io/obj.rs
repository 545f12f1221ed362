//! Wavefront OBJ: `v x y z [w]` vertices and `f` faces whose corners are `i`,
//! `i/t`, `i//n` or `i/t/n` (1-based, or negative for relative indices); polygons
//! are fan-triangulated; everything else (normals, texture coordinates, groups,
//! materials, lines) is ignored.
//!
//! OBJ is parsed here rather than through `tobj`: `tobj` renumbers vertices in the
//! order faces first use them (and splits them at texture seams in its
//! single-index mode), and a correspondence benchmark needs the file's own vertex
//! order, which ground-truth files refer to.

use super::excerpt;
use crate::error::{MeshError, Result};
use crate::geometry::Vec3;
use crate::mesh::TriMesh;
use std::io::Write;
use std::path::Path;

/// Parse OBJ bytes; `path` names the file in error messages.
pub fn parse_obj(path: &Path, bytes: &[u8]) -> Result<TriMesh> {
    let text = super::off::as_text(path, bytes)?;
    let err = |line: usize, reason: String| MeshError::Parse {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut positions: Vec<Vec3> = Vec::new();
    // (line, corner indices as written) for every face, resolved after reading.
    let mut polys: Vec<(usize, Vec<i64>, usize)> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.split('#').next().unwrap_or("");
        let mut it = l.split_whitespace();
        match it.next() {
            Some("v") => {
                let mut p = [0.0; 3];
                for (k, slot) in p.iter_mut().enumerate() {
                    let t = it.next().ok_or_else(|| {
                        err(line, format!("vertex: expected 3 coordinates, found {k}"))
                    })?;
                    let v: f64 = t.parse().map_err(|_| {
                        err(
                            line,
                            format!("vertex: `{t}` is not a number", t = excerpt(t)),
                        )
                    })?;
                    if !v.is_finite() {
                        return Err(err(
                            line,
                            format!("vertex: coordinate `{t}` is not finite", t = excerpt(t)),
                        ));
                    }
                    *slot = v;
                }
                positions.push(p);
            }
            Some("f") => {
                let mut idx = Vec::new();
                for t in it {
                    let first = t.split('/').next().unwrap_or("");
                    let v: i64 = first.parse().map_err(|_| {
                        err(
                            line,
                            format!("face: `{t}` is not a vertex index", t = excerpt(t)),
                        )
                    })?;
                    idx.push(v);
                }
                if idx.len() < 3 {
                    return Err(err(
                        line,
                        format!("face: at least 3 corners needed, found {}", idx.len()),
                    ));
                }
                // Relative indices refer to the vertices read so far.
                polys.push((line, idx, positions.len()));
            }
            _ => {}
        }
    }
    if positions.is_empty() {
        return Err(err(0, "no vertices (`v` lines)".into()));
    }
    if polys.is_empty() {
        return Err(err(0, "no faces (`f` lines)".into()));
    }
    let n = positions.len() as i64;
    let mut faces = Vec::new();
    for (line, idx, seen) in polys {
        let mut t = Vec::with_capacity(idx.len());
        for v in idx {
            let z = if v > 0 { v - 1 } else { seen as i64 + v };
            if v == 0 || z < 0 || z >= n {
                return Err(err(
                    line,
                    format!("face: vertex index {v} out of range ({n} vertices)"),
                ));
            }
            t.push(z as u32);
        }
        for k in 1..t.len() - 1 {
            faces.push([t[0], t[k], t[k + 1]]);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_file_order_and_resolves_relative_indices() {
        let text =
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf -4//1 -3//1 -2//1\nf 1/1 3/1 4/1\n";
        let m = parse_obj(Path::new("r.obj"), text.as_bytes()).unwrap();
        assert_eq!(m.faces(), &[[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.positions()[3], [0.0, 1.0, 0.0]);
        let e = parse_obj(Path::new("r.obj"), b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n").unwrap_err();
        assert!(matches!(e, MeshError::Parse { line: 4, .. }), "{e}");
    }
}
