//! OFF reading and writing, in every form found in the wild.
//!
//! Accepted: the keywords `OFF`, `COFF`, `NOFF`, `CNOFF`, `STOFF` (with or without
//! trailing spaces, or missing altogether), counts on the header line or the next
//! one, `#` comments, extra per-vertex values (colours, normals, texture
//! coordinates: ignored), standard face lines `n i_1 .. i_n [colour]` with 0-based
//! indices (polygons are fan-triangulated), and the SHREC'10 variant whose face
//! lines are `i j k`, 1-based, with no leading count (detected when the first face
//! line holds exactly three indices; such files are 0-based only if an index 0
//! occurs). The third header count (edges) is ignored.

use super::excerpt;
use crate::error::{MeshError, Result};
use crate::geometry::Vec3;
use crate::mesh::TriMesh;
use std::io::Write;
use std::path::Path;

/// Lines of a text file with comments stripped, blank lines skipped, and 1-based
/// line numbers kept for error messages.
struct Lines<'a> {
    inner: std::iter::Enumerate<std::str::Lines<'a>>,
    last_line: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Self {
            inner: text.lines().enumerate(),
            last_line: 0,
        }
    }

    /// The next non-blank line, as `(line number, content without comment)`.
    fn next_content(&mut self) -> Option<(usize, &'a str)> {
        for (i, l) in self.inner.by_ref() {
            self.last_line = i + 1;
            let l = match l.find('#') {
                Some(c) => &l[..c],
                None => l,
            };
            if !l.trim().is_empty() {
                return Some((i + 1, l));
            }
        }
        None
    }
}

/// Decode a file's bytes as UTF-8 text, or say where it is not.
/// `bytes` as UTF-8 text, without the byte order mark some editors write
/// first.
pub(crate) fn as_text<'a>(path: &Path, bytes: &'a [u8]) -> Result<&'a str> {
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    std::str::from_utf8(bytes).map_err(|e| {
        let upto = &bytes[..e.valid_up_to()];
        let line = upto.iter().filter(|&&b| b == b'\n').count() + 1;
        MeshError::Parse {
            path: path.to_path_buf(),
            line,
            reason: format!(
                "not a text file (invalid UTF-8 at byte {})",
                e.valid_up_to()
            ),
        }
    })
}

/// The vertex and face counts an OFF header declares, and the line of the
/// counts; `lines` is left after the header.
fn header(path: &Path, lines: &mut Lines<'_>) -> Result<(usize, usize, usize)> {
    let err = |line: usize, reason: String| MeshError::Parse {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let Some((hline, header)) = lines.next_content() else {
        return Err(err(0, "empty file: expected an `OFF` header".into()));
    };
    let mut tokens = header.split_whitespace().peekable();
    let first = tokens.peek().copied().unwrap_or("");
    let mut count_tokens: Vec<(usize, &str)> = Vec::new();
    if first
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic())
    {
        let kw = first.to_ascii_uppercase();
        if !kw.ends_with("OFF") {
            return Err(err(
                hline,
                format!("expected an `OFF` header, found `{first}`"),
            ));
        }
        tokens.next();
        if tokens
            .peek()
            .is_some_and(|t| t.eq_ignore_ascii_case("BINARY"))
        {
            return Err(err(hline, "binary OFF is not supported".into()));
        }
    }
    count_tokens.extend(tokens.map(|t| (hline, t)));
    if count_tokens.is_empty() {
        let Some((l, c)) = lines.next_content() else {
            return Err(err(
                lines.last_line,
                "file ends before the vertex and face counts".into(),
            ));
        };
        count_tokens.extend(c.split_whitespace().map(|t| (l, t)));
    }
    if count_tokens.len() < 2 || count_tokens.len() > 3 {
        return Err(err(
            count_tokens[0].0,
            format!(
                "expected `vertices faces [edges]` counts, found {} values",
                count_tokens.len()
            ),
        ));
    }
    let count = |i: usize, what: &str| -> Result<usize> {
        let (l, t) = count_tokens[i];
        t.parse::<usize>().map_err(|_| {
            err(
                l,
                format!(
                    "the {what} count `{t}` is not a non-negative integer",
                    t = excerpt(t)
                ),
            )
        })
    };
    let nv = count(0, "vertex")?;
    let nf = count(1, "face")?;
    if count_tokens.len() == 3 {
        count(2, "edge")?;
    }
    let cline = count_tokens[0].0;
    Ok((nv, nf, cline))
}

/// The vertex and face counts declared by the header of an OFF file, read from
/// its first bytes only (the body is not checked).
pub fn off_counts(path: &Path) -> Result<(usize, usize)> {
    use std::io::Read;
    let mut head = Vec::with_capacity(4096);
    std::fs::File::open(path)
        .and_then(|f| f.take(4096).read_to_end(&mut head))
        .map_err(|source| MeshError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    // Cut at the last full line so that a count is never read half.
    if head.len() == 4096
        && let Some(p) = head.iter().rposition(|&b| b == b'\n')
    {
        head.truncate(p + 1);
    }
    let text = as_text(path, &head)?;
    let mut lines = Lines::new(text);
    let (nv, nf, _) = header(path, &mut lines)?;
    Ok((nv, nf))
}

/// Parse OFF text; `path` is used in error messages only.
pub fn parse_off(path: &Path, text: &str) -> Result<TriMesh> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let err = |line: usize, reason: String| MeshError::Parse {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut lines = Lines::new(text);
    let (nv, nf, cline) = header(path, &mut lines)?;
    // A vertex line holds at least 6 bytes ("0 0 0\n"), a face line at least 6.
    if nv.saturating_add(nf).saturating_mul(6) > text.len() {
        return Err(err(
            cline,
            format!(
                "the header declares {nv} vertices and {nf} faces, more than the file can hold \
                 ({} bytes): truncated file or wrong counts",
                text.len()
            ),
        ));
    }
    if nv == 0 || nf == 0 {
        return Err(err(
            cline,
            format!("the header declares {nv} vertices and {nf} faces"),
        ));
    }
    if nv > u32::MAX as usize {
        return Err(err(
            cline,
            format!("{nv} vertices exceed the u32 index range"),
        ));
    }

    let mut positions: Vec<Vec3> = Vec::with_capacity(nv);
    for i in 0..nv {
        let Some((l, c)) = lines.next_content() else {
            return Err(err(
                lines.last_line,
                format!("file ends after {i} of {nv} vertices"),
            ));
        };
        let mut p = [0.0; 3];
        let mut it = c.split_whitespace();
        for (k, slot) in p.iter_mut().enumerate() {
            let Some(t) = it.next() else {
                return Err(err(
                    l,
                    format!("vertex {i}: expected 3 coordinates, found {k}"),
                ));
            };
            let v: f64 = t.parse().map_err(|_| {
                err(
                    l,
                    format!("vertex {i}: `{t}` is not a number", t = excerpt(t)),
                )
            })?;
            if !v.is_finite() {
                return Err(err(
                    l,
                    format!("vertex {i}: coordinate `{t}` is not finite", t = excerpt(t)),
                ));
            }
            *slot = v;
        }
        positions.push(p);
    }

    // Face lines: (line, indices) as i64 so negative values are caught.
    let mut raw: Vec<(usize, Vec<i64>)> = Vec::with_capacity(nf);
    let mut counted: Option<bool> = None;
    for i in 0..nf {
        let Some((l, c)) = lines.next_content() else {
            return Err(err(
                lines.last_line,
                format!("file ends after {i} of {nf} faces"),
            ));
        };
        let toks: Vec<&str> = c.split_whitespace().collect();
        let has_count = *counted.get_or_insert(toks.len() != 3);
        let ints = |ts: &[&str]| -> Result<Vec<i64>> {
            ts.iter()
                .map(|t| {
                    t.parse::<i64>().map_err(|_| {
                        err(
                            l,
                            format!("face {i}: `{t}` is not an integer index", t = excerpt(t)),
                        )
                    })
                })
                .collect()
        };
        let idx = if has_count {
            let n: usize = toks[0].parse().map_err(|_| {
                err(
                    l,
                    format!("face {i}: the vertex count `{}` is not an integer", toks[0]),
                )
            })?;
            if n < 3 {
                return Err(err(
                    l,
                    format!("face {i}: a face needs at least 3 vertices, found {n}"),
                ));
            }
            if toks.len() < n + 1 {
                return Err(err(
                    l,
                    format!(
                        "face {i}: declares {n} vertices but lists {}",
                        toks.len() - 1
                    ),
                ));
            }
            // Anything after the indices is a colour: ignored.
            ints(&toks[1..=n])?
        } else {
            if toks.len() != 3 {
                return Err(err(
                    l,
                    format!(
                        "face {i}: expected 3 indices like the faces before, found {}",
                        toks.len()
                    ),
                ));
            }
            ints(&toks)?
        };
        raw.push((l, idx));
    }
    if let Some((l, _)) = lines.next_content() {
        return Err(err(
            l,
            format!("unexpected content after the {nf} faces the header declares"),
        ));
    }

    // The count-less (SHREC'10) variant is 1-based unless an index 0 occurs.
    let base: i64 = match counted {
        Some(false) if !raw.iter().any(|(_, ix)| ix.contains(&0)) => 1,
        _ => 0,
    };
    let mut faces: Vec<[u32; 3]> = Vec::with_capacity(nf);
    for (i, (l, ix)) in raw.iter().enumerate() {
        let mut t = Vec::with_capacity(ix.len());
        for &v in ix {
            let z = v - base;
            if z < 0 || z >= nv as i64 {
                return Err(err(
                    *l,
                    format!(
                        "face {i}: vertex index {v} out of range ({}-based, {nv} vertices)",
                        base
                    ),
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

/// Write standard OFF (`3 i j k`, 0-based), with 17 significant digits so that
/// positions survive a round trip exactly.
pub fn write_off(mesh: &TriMesh, out: &mut impl Write) -> std::io::Result<()> {
    writeln!(out, "OFF")?;
    writeln!(out, "{} {} 0", mesh.n_vertices(), mesh.n_faces())?;
    for p in mesh.positions() {
        writeln!(out, "{:?} {:?} {:?}", p[0], p[1], p[2])?;
    }
    for t in mesh.faces() {
        writeln!(out, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<TriMesh> {
        parse_off(Path::new("t.off"), s)
    }

    #[test]
    fn standard_with_comments_colours_and_quads() {
        let m = parse(
            "# a comment\nOFF\n# counts\n5 2 0\n0 0 0\n1 0 0 # trailing\n1 1 0\n0 1 0\n\n2 2 2\n\
             4 0 1 2 3 255 0 0\n3 0 1 4\n",
        )
        .unwrap();
        assert_eq!(m.n_vertices(), 5);
        assert_eq!(m.faces(), &[[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
    }

    #[test]
    fn shrec_variant_is_one_based() {
        let m = parse("OFF \n3 1 3\n0 0 0\n1 0 0\n0 1 0\n1 2 3\n").unwrap();
        assert_eq!(m.faces(), &[[0, 1, 2]]);
    }

    #[test]
    fn counts_on_header_line_and_keywords() {
        let m = parse("OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap();
        assert_eq!(m.n_faces(), 1);
        let m =
            parse("COFF\n3 1 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n3 0 1 2\n").unwrap();
        assert_eq!(m.n_vertices(), 3);
        let m = parse("NOFF\n3 1\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 2 1 0\n").unwrap();
        assert_eq!(m.faces(), &[[2, 1, 0]]);
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").unwrap_err();
        assert!(matches!(e, MeshError::Parse { line: 6, .. }), "{e}");
        let e = parse("OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n").unwrap_err();
        assert!(matches!(e, MeshError::Parse { line: 4, .. }), "{e}");
        let e = parse("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap_err();
        assert!(
            e.to_string().contains("file ends after 1 of 2 faces"),
            "{e}"
        );
        let e = parse("PLY\n3 2 0\n").unwrap_err();
        assert!(matches!(e, MeshError::Parse { line: 1, .. }), "{e}");
    }
}
