//! Correspondence files: what `runner match` writes and what `runner
//! evaluate`, `runner score` and the external methods' outputs are read with.
//!
//! A file is in one of four formats ([`MapFormat`]), named by a header line
//! `# map_format: NAME` (a comment, so readers that ignore comments still read
//! the rest) or by the caller (a methods file's `map_format`, `--map-format`):
//!
//! - `dense`: line `y` holds the point of `X` matched to vertex `y` of `Y`: a
//!   1-based vertex id (`17`, or `17.000000` as in SHREC'10 label files) or a
//!   point on a face, `f<face> <b0> <b1> <b2>` (1-based face id, barycentric
//!   coordinates summing to 1). A `.labels` file is a dense map.
//! - `dense0`: line `y` holds a 0-based vertex id of `X` (a point map as numpy
//!   and pyFM write it; `17` or `1.7e+01`).
//! - `sparse`: lines `y x`, a 1-based vertex (or face point) of `Y` and the
//!   point of `X` matched to it.
//! - `surface`: lines `y face b1 b2 b3`, a 1-based vertex of `Y`, a 1-based face
//!   of `X` and barycentric coordinates on it (sub-vertex output). A surface
//!   file listing every vertex of `Y` once, in order, is a dense map; any
//!   other is sparse.
//!
//! Without a header or a caller's choice, one point per line reads as `dense`
//! and two as `sparse`. Blank lines and text after `#` are ignored. Every
//! malformed line is an error naming the file, the line and the problem;
//! ranges are checked against the meshes by [`Correspondence::validate`].

use crate::error::{BenchError, Result};
use mesh_core::io::excerpt;
use mesh_core::{Correspondence, Density, FaceId, SurfacePoint, TriMesh, VertexId};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The layout of a correspondence file (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MapFormat {
    /// One 1-based point of `X` per vertex of `Y` (the `.labels` format).
    Dense,
    /// One 0-based vertex of `X` per vertex of `Y`.
    Dense0,
    /// Lines `y x`, 1-based.
    Sparse,
    /// Lines `y face b1 b2 b3`, 1-based.
    Surface,
}

impl MapFormat {
    /// Every format, in the order of the module docs.
    pub const ALL: [MapFormat; 4] = [
        MapFormat::Dense,
        MapFormat::Dense0,
        MapFormat::Sparse,
        MapFormat::Surface,
    ];

    /// The name used in headers and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            MapFormat::Dense => "dense",
            MapFormat::Dense0 => "dense0",
            MapFormat::Sparse => "sparse",
            MapFormat::Surface => "surface",
        }
    }
}

impl std::str::FromStr for MapFormat {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        crate::by_name(s, &MapFormat::ALL, MapFormat::name, "map format")
    }
}

/// The header line's key.
const HEADER_KEY: &str = "map_format:";

/// A whole number in `[min, u32::MAX]` written as an integer or a float.
fn parse_index(t: &str, min: f64, what: &str) -> std::result::Result<u32, String> {
    let v: f64 = t
        .parse()
        .map_err(|_| format!("expected {what}, found `{t}`", t = excerpt(t)))?;
    if !v.is_finite() || v.fract() != 0.0 || v < min || v > f64::from(u32::MAX) {
        return Err(format!("`{t}` is not {what}", t = excerpt(t)));
    }
    Ok(v as u32)
}

fn parse_bary<'a>(
    tokens: &mut impl Iterator<Item = &'a str>,
    after: &str,
) -> std::result::Result<[f64; 3], String> {
    let mut bary = [0.0; 3];
    for b in bary.iter_mut() {
        let s = tokens.next().ok_or_else(|| {
            format!(
                "`{after}` needs three barycentric coordinates",
                after = excerpt(after)
            )
        })?;
        *b = s
            .parse()
            .map_err(|_| format!("`{s}` is not a barycentric coordinate", s = excerpt(s)))?;
    }
    Ok(bary)
}

/// A 1-based point: a vertex id or `f<face> b0 b1 b2`.
fn parse_point<'a>(
    tokens: &mut impl Iterator<Item = &'a str>,
) -> std::result::Result<Option<SurfacePoint>, String> {
    let Some(t) = tokens.next() else {
        return Ok(None);
    };
    if let Some(face) = t.strip_prefix('f') {
        let f: u32 = face
            .parse()
            .map_err(|_| format!("`{t}`: expected `f<face id>`", t = excerpt(t)))?;
        if f == 0 {
            return Err("face ids are 1-based".into());
        }
        let bary = parse_bary(tokens, t)?;
        return Ok(Some(SurfacePoint::Face {
            face: FaceId(f - 1),
            bary,
        }));
    }
    if t.parse::<f64>().is_err() {
        return Err(format!(
            "expected a vertex id or `f<face> b0 b1 b2`, found `{t}`",
            t = excerpt(t)
        ));
    }
    let v = parse_index(t, 1.0, "a 1-based vertex id")?;
    Ok(Some(SurfacePoint::Vertex(VertexId(v - 1))))
}

/// The format a header line names, if `line` (comment included) is one.
fn header_format(line: &str) -> Option<std::result::Result<MapFormat, String>> {
    let comment = line.trim().strip_prefix('#')?.trim();
    let name = comment.strip_prefix(HEADER_KEY)?.trim();
    Some(name.parse())
}

/// One line's points.
enum Line {
    One(SurfacePoint),
    Two(SurfacePoint, SurfacePoint),
}

fn parse_line(format: Option<MapFormat>, line: &str) -> std::result::Result<Line, String> {
    let mut tokens = line.split_whitespace();
    let line = match format {
        None | Some(MapFormat::Dense) | Some(MapFormat::Sparse) => {
            let a = parse_point(&mut tokens)?;
            let b = parse_point(&mut tokens)?;
            match (a, b, format) {
                (Some(x), None, None | Some(MapFormat::Dense)) => Line::One(x),
                (Some(y), Some(x), None | Some(MapFormat::Sparse)) => Line::Two(y, x),
                (Some(_), Some(_), _) => {
                    return Err("two points on a line of a dense map".into());
                }
                (Some(_), None, _) => {
                    return Err("one point on a line of a sparse map (expected `y x`)".into());
                }
                (None, _, _) => return Err("empty line".into()),
            }
        }
        Some(MapFormat::Dense0) => {
            let t = tokens.next().ok_or("empty line")?;
            let v = parse_index(t, 0.0, "a 0-based vertex id")?;
            Line::One(SurfacePoint::Vertex(VertexId(v)))
        }
        Some(MapFormat::Surface) => {
            let t = tokens.next().ok_or("empty line")?;
            let y = parse_index(t, 1.0, "a 1-based vertex id of Y")?;
            let f = tokens
                .next()
                .ok_or("expected `y face b1 b2 b3`, found one number")?;
            let face = parse_index(f, 1.0, "a 1-based face id of X")?;
            let bary = parse_bary(&mut tokens, f)?;
            Line::Two(
                SurfacePoint::Vertex(VertexId(y - 1)),
                SurfacePoint::Face {
                    face: FaceId(face - 1),
                    bary,
                },
            )
        }
    };
    if let Some(extra) = tokens.next() {
        return Err(format!(
            "unexpected `{extra}` at the end of the line",
            extra = excerpt(extra)
        ));
    }
    Ok(line)
}

/// Parse a correspondence file's text (`path` for messages), in `format` if
/// given, else the format its header names, else by the points per line.
pub fn parse_correspondence(
    path: &Path,
    text: &str,
    format: Option<MapFormat>,
) -> Result<Correspondence> {
    parse_map_file(path, text, format).map(|m| m.correspondence)
}

/// A correspondence read from a file, with the line each pair came from
/// (for messages that point into the file).
#[derive(Clone, Debug)]
pub struct MapFile {
    /// The file.
    pub path: PathBuf,
    /// What it holds.
    pub correspondence: Correspondence,
    /// The 1-based line of each pair.
    lines: Vec<usize>,
    /// Whether its vertex ids are 0-based (`dense0`).
    zero_based: bool,
}

impl MapFile {
    /// Check every point against `y` and `x`: the error names the file, the
    /// line and the id as the file writes it.
    pub fn check(&self, y: &TriMesh, x: &TriMesh) -> Result<()> {
        let c = &self.correspondence;
        let err = |line: usize, reason: String| BenchError::Parse {
            path: self.path.clone(),
            line,
            reason,
        };
        if c.density == Density::Dense && c.pairs.len() != y.n_vertices() {
            return Err(err(
                self.lines.last().copied().unwrap_or(0),
                format!(
                    "{} points for the {} vertices of Y (a dense map has one per vertex)",
                    c.pairs.len(),
                    y.n_vertices()
                ),
            ));
        }
        for (k, (p, q)) in c.pairs.iter().enumerate() {
            let line = self.lines.get(k).copied().unwrap_or(0);
            for (point, mesh, side) in [(p, y, "Y"), (q, x, "X")] {
                if let Some(problem) = self.point_problem(point, mesh, side) {
                    return Err(err(line, problem));
                }
            }
        }
        if c.density == Density::Sparse
            && let Some((first, again, vertex)) = c.repeated_point(y)
        {
            let line_of = |k: usize| self.lines.get(k).copied().unwrap_or(0);
            return Err(err(
                line_of(again),
                format!(
                    "vertex {} of Y again (first on line {}): a sparse map holds each point of Y at most once",
                    vertex.0 + u32::from(!self.zero_based),
                    line_of(first)
                ),
            ));
        }
        c.validate(y, x).map_err(|e| err(0, e.to_string()))
    }

    /// What is wrong with `point` on `mesh` (the shape `side`), numbered as
    /// the file numbers it.
    fn point_problem(&self, point: &SurfacePoint, mesh: &TriMesh, side: &str) -> Option<String> {
        let base = u32::from(!self.zero_based);
        match *point {
            SurfacePoint::Vertex(v) if v.idx() >= mesh.n_vertices() => Some(format!(
                "vertex {} is not a vertex of {side}: it has {} vertices, numbered from {base}",
                v.0 + base,
                mesh.n_vertices()
            )),
            SurfacePoint::Face { face, .. } if face.idx() >= mesh.n_faces() => Some(format!(
                "face {} is not a face of {side}: it has {} faces, numbered from 1",
                face.0 + 1,
                mesh.n_faces()
            )),
            SurfacePoint::Face { face, bary } => point.validate(mesh).err().map(|_| {
                format!(
                    "barycentric coordinates {} {} {} on face {} of {side} are not a point of it (each at least 0, summing to 1)",
                    bary[0],
                    bary[1],
                    bary[2],
                    face.0 + 1
                )
            }),
            SurfacePoint::Vertex(_) => None,
        }
    }
}

/// Parse a correspondence file's text as [`parse_correspondence`] does,
/// keeping the line of each pair.
pub fn parse_map_file(path: &Path, text: &str, format: Option<MapFormat>) -> Result<MapFile> {
    let err = |line: usize, reason: String| BenchError::Parse {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut format = format;
    let mut singles = Vec::new();
    let mut doubles = Vec::new();
    let mut lines = Vec::new();
    let mut seen_data = false;
    // A text editor's byte order mark is not part of the first line.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (i, raw) in text.lines().enumerate() {
        if !seen_data && let Some(named) = header_format(raw) {
            let named = named.map_err(|r| err(i + 1, r))?;
            match format {
                Some(f) if f != named => {
                    return Err(err(
                        i + 1,
                        format!(
                            "the header names format `{}` but `{}` was expected",
                            named.name(),
                            f.name()
                        ),
                    ));
                }
                _ => format = Some(named),
            }
            continue;
        }
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        seen_data = true;
        match parse_line(format, line).map_err(|r| err(i + 1, r))? {
            Line::One(x) => singles.push(x),
            Line::Two(y, x) => doubles.push((y, x)),
        }
        lines.push(i + 1);
        if !singles.is_empty() && !doubles.is_empty() {
            return Err(err(
                i + 1,
                "mixes one-point lines (a dense map) and two-point lines (a sparse map)".into(),
            ));
        }
    }
    if singles.is_empty() && doubles.is_empty() {
        return Err(err(0, "no correspondence in the file".into()));
    }
    if !doubles.is_empty() {
        let in_order = doubles
            .iter()
            .enumerate()
            .all(|(k, (y, _))| *y == SurfacePoint::Vertex(VertexId(k as u32)));
        let mut c = Correspondence::sparse(doubles);
        if format == Some(MapFormat::Surface) && in_order {
            c.density = Density::Dense;
        }
        return Ok(MapFile {
            path: path.to_path_buf(),
            correspondence: c,
            lines,
            zero_based: false,
        });
    }
    let mut c = Correspondence::sparse(
        singles
            .into_iter()
            .enumerate()
            .map(|(y, x)| (SurfacePoint::Vertex(VertexId(y as u32)), x))
            .collect(),
    );
    c.density = Density::Dense;
    Ok(MapFile {
        path: path.to_path_buf(),
        correspondence: c,
        lines,
        zero_based: format == Some(MapFormat::Dense0),
    })
}

/// Read a correspondence file (see [`parse_correspondence`]).
pub fn read_correspondence(
    path: impl AsRef<Path>,
    format: Option<MapFormat>,
) -> Result<Correspondence> {
    read_map_file(path, format).map(|m| m.correspondence)
}

/// Read a correspondence file, keeping the line of each pair (see
/// [`MapFile::check`]).
pub fn read_map_file(path: impl AsRef<Path>, format: Option<MapFormat>) -> Result<MapFile> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| mesh_core::MeshError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = std::str::from_utf8(&bytes).map_err(|e| BenchError::Parse {
        path: path.to_path_buf(),
        line: 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count(),
        reason: "not UTF-8 text".into(),
    })?;
    parse_map_file(path, text, format)
}

fn write_point(p: &SurfacePoint, w: &mut impl Write) -> std::io::Result<()> {
    match *p {
        SurfacePoint::Vertex(v) => write!(w, "{}", v.0 + 1),
        SurfacePoint::Face { face, bary } => {
            write!(w, "f{} {} {} {}", face.0 + 1, bary[0], bary[1], bary[2])
        }
    }
}

/// Write `c` in the default formats (dense: one point per line; sparse: two),
/// without a header, as `runner match` always has.
pub fn write_correspondence(c: &Correspondence, w: &mut impl Write) -> std::io::Result<()> {
    for (y, x) in &c.pairs {
        if c.density == Density::Sparse {
            write_point(y, w)?;
            write!(w, " ")?;
        }
        write_point(x, w)?;
        writeln!(w)?;
    }
    Ok(())
}

/// Write `c` to `path` (atomically).
pub fn save_correspondence(c: &Correspondence, path: impl AsRef<Path>) -> Result<()> {
    Ok(mesh_core::io::write_output(path.as_ref(), |w| {
        write_correspondence(c, w)
    })?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, format: Option<MapFormat>) -> Result<Correspondence> {
        parse_correspondence(Path::new("m.txt"), text, format)
    }

    #[test]
    fn dense_sparse_and_face_points_round_trip() {
        let dense = parse("3\n1.000000\n# comment\nf2 0.25 0.25 0.5\n", None).unwrap();
        assert_eq!(dense.density, Density::Dense);
        assert_eq!(dense.pairs.len(), 3);
        assert_eq!(dense.pairs[1].1, SurfacePoint::Vertex(VertexId(0)));
        let sparse = parse("1 4\nf1 1 0 0 2\n", None).unwrap();
        assert_eq!(sparse.density, Density::Sparse);
        for c in [dense, sparse] {
            let mut buf = Vec::new();
            write_correspondence(&c, &mut buf).unwrap();
            let back = parse(std::str::from_utf8(&buf).unwrap(), None).unwrap();
            assert_eq!(back, c);
        }
    }

    #[test]
    fn every_format_reads_the_same_map() {
        // Vertex y of Y -> vertex 2 - y of X, three vertices, in each format.
        let want = Correspondence::dense(&[2, 1, 0]);
        for (text, format) in [
            ("3\n2\n1\n", None),
            ("# map_format: dense\n3\n2\n1\n", None),
            ("# map_format: dense0\n2\n1\n0\n", None),
            ("2.000000e+00\n1\n0\n", Some(MapFormat::Dense0)),
            ("# map_format: sparse\n1 3\n2 2\n3 1\n", None),
        ] {
            let c = parse(text, format).unwrap();
            let dense = Correspondence {
                density: Density::Dense,
                ..c.clone()
            };
            assert_eq!(dense.pairs, want.pairs, "{text:?}");
            let expected = if text.contains("sparse") {
                Density::Sparse
            } else {
                Density::Dense
            };
            assert_eq!(c.density, expected, "{text:?}");
        }
        // Surface points: in vertex order, a dense map; otherwise sparse.
        let s = parse(
            "# map_format: surface\n1 2 0.5 0.25 0.25\n2 1 1 0 0\n",
            None,
        )
        .unwrap();
        assert_eq!(s.density, Density::Dense);
        assert_eq!(
            s.pairs[0],
            (
                SurfacePoint::Vertex(VertexId(0)),
                SurfacePoint::Face {
                    face: FaceId(1),
                    bary: [0.5, 0.25, 0.25]
                }
            )
        );
        let s = parse("2 2 0.5 0.25 0.25\n", Some(MapFormat::Surface)).unwrap();
        assert_eq!(s.density, Density::Sparse);
    }

    #[test]
    fn malformed_lines_name_the_line() {
        use MapFormat::*;
        for (text, format, line, what) in [
            ("1\n0\n", None, 2, "1-based"),
            ("1\nx\n", None, 2, "expected a vertex id"),
            ("1 2\n3\n", None, 2, "mixes"),
            ("f3 0.5 0.5\n", None, 1, "three barycentric"),
            ("1 2 3\n", None, 1, "unexpected"),
            ("# nothing\n", None, 0, "no correspondence"),
            ("0\n-1\n", Some(Dense0), 2, "0-based"),
            ("0\n1.5\n", Some(Dense0), 2, "0-based"),
            ("1\n2 3\n", Some(Dense), 2, "two points"),
            ("1 2\n3\n", Some(Sparse), 2, "one point"),
            ("1 2 0.5 0.5\n", Some(Surface), 1, "three barycentric"),
            ("1 0 1 0 0\n", Some(Surface), 1, "1-based face"),
            ("1\n", Some(Surface), 1, "one number"),
            ("# map_format: fancy\n1\n", None, 1, "unknown map format"),
            ("# map_format: dense0\n1\n", Some(Sparse), 1, "header names"),
        ] {
            let e = parse(text, format).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("m.txt:{line}:")) && e.contains(what),
                "{text:?}: {e}"
            );
        }
    }

    #[test]
    fn format_names_parse_back() {
        for f in MapFormat::ALL {
            assert_eq!(f.name().parse::<MapFormat>(), Ok(f));
        }
        assert!("dense1".parse::<MapFormat>().is_err());
    }
}
