//! Reading a dataset in the SHREC'10 layout.
//!
//! One directory holds, per shape `NNNN`: the null `NNNN.null.0.off`, its
//! symmetry map `NNNN.null.0.sym` (labels format: line `v` holds the 1-based
//! vertex symmetric to vertex `v`), and per class and strength
//! `NNNN.<class>.<k>.off` with `NNNN.<class>.<k>.labels` (line `y` holds the
//! 1-based null vertex corresponding to vertex `y` of the transformed shape).
//!
//! [`Dataset::open`] lists the pairs whose files are all present and consistent,
//! reading only the OFF headers and the label files; everything else is reported
//! file by file in [`Dataset::problems`], and the readable pairs still load.
//! Meshes are read on demand.

use crate::class::{PairKey, null_stem};
use crate::error::{DatasetError, Result};
use mesh_core::symmetry::mirror_map;
use mesh_core::{TriMesh, io};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Fraction of vertices that must be in 2-cycles of the mirror map for it to
/// stand in for a missing `.sym` file.
pub const MIN_MIRROR_INVOLUTION: f64 = 0.9;

/// A file of the dataset that could not be used, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// The file (present or expected).
    pub file: PathBuf,
    /// What is wrong.
    pub reason: String,
}

/// A transformed shape whose mesh, labels and null are present and consistent.
#[derive(Clone, Debug)]
pub struct PairEntry {
    /// Shape, class, strength.
    pub key: PairKey,
    /// The transformed mesh.
    pub mesh: PathBuf,
    /// Its ground truth.
    pub labels: PathBuf,
    /// Vertex count of the transformed mesh (from its header).
    pub n_vertices: usize,
}

/// A null shape of the dataset.
#[derive(Clone, Debug)]
pub struct NullEntry {
    /// The null mesh.
    pub mesh: PathBuf,
    /// Its symmetry map, when the file exists.
    pub sym: Option<PathBuf>,
    /// Vertex count (from its header).
    pub n_vertices: usize,
}

/// A transformed shape, loaded.
#[derive(Clone, Debug)]
pub struct LoadedPair {
    /// The transformed shape.
    pub mesh: TriMesh,
    /// `labels[y]`: the null vertex corresponding to vertex `y` (0-based).
    pub labels: Vec<u32>,
}

/// A dataset directory in the SHREC'10 layout.
#[derive(Clone, Debug)]
pub struct Dataset {
    dir: PathBuf,
    nulls: BTreeMap<u16, NullEntry>,
    pairs: Vec<PairEntry>,
    problems: Vec<Problem>,
}

/// What a file name says, if it follows the layout.
enum Name {
    Null { shape: u16, ext: String },
    Pair { key: PairKey, ext: String },
}

fn parse_name(name: &str) -> std::result::Result<Option<Name>, String> {
    let parts: Vec<&str> = name.split('.').collect();
    if parts.len() != 4 || parts[0].len() != 4 || !parts[0].bytes().all(|b| b.is_ascii_digit()) {
        return Ok(None);
    }
    let ext = parts[3].to_string();
    if !matches!(ext.as_str(), "off" | "labels" | "sym") {
        return Ok(None);
    }
    let shape: u16 = parts[0].parse().map_err(|_| "bad shape id".to_string())?;
    if parts[1] == "null" {
        if parts[2] != "0" {
            return Err(format!("a null shape has strength 0, not `{}`", parts[2]));
        }
        return Ok(Some(Name::Null { shape, ext }));
    }
    let key: PairKey = parts[..3].join(".").parse()?;
    Ok(Some(Name::Pair { key, ext }))
}

impl Dataset {
    /// Scan `dir`. Fails only when the directory cannot be listed; every
    /// unusable file is reported in [`Dataset::problems`].
    pub fn open(dir: impl AsRef<Path>) -> Result<Self> {
        let dir = dir.as_ref().to_path_buf();
        let entries = std::fs::read_dir(&dir).map_err(|source| mesh_core::MeshError::Io {
            path: dir.clone(),
            source,
        })?;
        let mut problems = Vec::new();
        let mut null_files: BTreeMap<u16, BTreeSet<String>> = BTreeMap::new();
        let mut pair_files: BTreeMap<PairKey, BTreeSet<String>> = BTreeMap::new();
        let mut names: Vec<String> = entries
            .filter_map(|e| e.ok())
            .filter_map(|e| e.file_name().into_string().ok())
            .collect();
        names.sort();
        for name in names {
            match parse_name(&name) {
                Ok(None) => {}
                Ok(Some(Name::Null { shape, ext })) => {
                    if ext == "labels" {
                        problems.push(Problem {
                            file: dir.join(&name),
                            reason: "a null shape has no labels (its symmetry goes in .sym)".into(),
                        });
                    } else {
                        null_files.entry(shape).or_default().insert(ext);
                    }
                }
                Ok(Some(Name::Pair { key, ext })) => {
                    if ext == "sym" {
                        problems.push(Problem {
                            file: dir.join(&name),
                            reason: "only null shapes have a .sym file".into(),
                        });
                    } else {
                        pair_files.entry(key).or_default().insert(ext);
                    }
                }
                Err(reason) => problems.push(Problem {
                    file: dir.join(&name),
                    reason,
                }),
            }
        }
        let mut nulls = BTreeMap::new();
        for (shape, exts) in &null_files {
            let stem = null_stem(*shape);
            let mesh = dir.join(format!("{stem}.off"));
            if !exts.contains("off") {
                problems.push(Problem {
                    file: mesh,
                    reason: "missing: the null mesh of this shape".into(),
                });
                continue;
            }
            match io::off_counts(&mesh) {
                Ok((nv, _)) => {
                    let sym = exts
                        .contains("sym")
                        .then(|| dir.join(format!("{stem}.sym")));
                    nulls.insert(
                        *shape,
                        NullEntry {
                            mesh,
                            sym,
                            n_vertices: nv,
                        },
                    );
                }
                Err(e) => problems.push(Problem {
                    reason: reason_of(&e, &mesh),
                    file: mesh,
                }),
            }
        }
        let mut pairs = Vec::new();
        for (key, exts) in &pair_files {
            let stem = key.stem();
            let mesh = dir.join(format!("{stem}.off"));
            let labels = dir.join(format!("{stem}.labels"));
            let Some(null) = nulls.get(&key.shape) else {
                problems.push(Problem {
                    file: dir.join(format!("{}.off", null_stem(key.shape))),
                    reason: format!("missing or unreadable: the null shape of {stem}"),
                });
                continue;
            };
            if !exts.contains("off") {
                problems.push(Problem {
                    file: mesh,
                    reason: "missing: the transformed mesh (its labels are present)".into(),
                });
                continue;
            }
            if !exts.contains("labels") {
                problems.push(Problem {
                    file: labels,
                    reason: "missing: the ground truth of the transformed mesh".into(),
                });
                continue;
            }
            let nv = match io::off_counts(&mesh) {
                Ok((nv, _)) => nv,
                Err(e) => {
                    problems.push(Problem {
                        reason: reason_of(&e, &mesh),
                        file: mesh,
                    });
                    continue;
                }
            };
            match io::read_labels(&labels, Some(null.n_vertices)) {
                Ok(l) if l.len() == nv => pairs.push(PairEntry {
                    key: *key,
                    mesh,
                    labels,
                    n_vertices: nv,
                }),
                Ok(l) => problems.push(Problem {
                    file: labels,
                    reason: format!(
                        "{} labels for a mesh of {nv} vertices ({stem}.off)",
                        l.len()
                    ),
                }),
                Err(e) => problems.push(Problem {
                    reason: reason_of(&e, &labels),
                    file: labels,
                }),
            }
        }
        Ok(Self {
            dir,
            nulls,
            pairs,
            problems,
        })
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The usable pairs, by shape, class (table order) and strength.
    pub fn pairs(&self) -> &[PairEntry] {
        &self.pairs
    }

    /// The null shapes found.
    pub fn nulls(&self) -> &BTreeMap<u16, NullEntry> {
        &self.nulls
    }

    /// Files that could not be used, one entry each.
    pub fn problems(&self) -> &[Problem] {
        &self.problems
    }

    /// Read the null mesh of `shape`.
    pub fn null_mesh(&self, shape: u16) -> Result<TriMesh> {
        let e = self.null_entry(shape)?;
        Ok(io::read_mesh(&e.mesh)?)
    }

    fn null_entry(&self, shape: u16) -> Result<&NullEntry> {
        self.nulls.get(&shape).ok_or_else(|| DatasetError::Missing {
            file: self.dir.join(format!("{}.off", null_stem(shape))),
            reason: format!("the null of shape {shape:04}"),
        })
    }

    /// Read a transformed shape and its ground truth, checked against each
    /// other and against the null's vertex count.
    pub fn load(&self, key: &PairKey) -> Result<LoadedPair> {
        let e = self
            .pairs
            .iter()
            .find(|p| p.key == *key)
            .ok_or_else(|| self.why_unusable(key))?;
        let null = self.null_entry(key.shape)?;
        let mesh = io::read_mesh(&e.mesh)?;
        let labels = io::read_labels(&e.labels, Some(null.n_vertices))?;
        if labels.len() != mesh.n_vertices() {
            return Err(DatasetError::Mismatch {
                file: e.labels.clone(),
                reason: format!(
                    "{} labels for a mesh of {} vertices",
                    labels.len(),
                    mesh.n_vertices()
                ),
            });
        }
        Ok(LoadedPair { mesh, labels })
    }

    /// Why `key` is not a usable pair: the scan's problem with one of its
    /// files or its null's, else its mesh is missing.
    fn why_unusable(&self, key: &PairKey) -> DatasetError {
        let stem = format!("{}.", key.stem());
        let null = format!("{}.", null_stem(key.shape));
        let own = |p: &&Problem| {
            p.file
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(&stem) || n.starts_with(&null))
        };
        match self.problems.iter().find(own) {
            Some(p) => DatasetError::Unusable {
                file: p.file.clone(),
                reason: p.reason.clone(),
            },
            None => DatasetError::Missing {
                file: self.dir.join(format!("{}.off", key.stem())),
                reason: "not a pair of this dataset".into(),
            },
        }
    }

    /// The files a run of `key` reads: the null's mesh and symmetry map
    /// (when it has one), the pair's mesh and labels; those the dataset
    /// lacks are left out.
    pub fn pair_files(&self, key: &PairKey) -> Vec<&Path> {
        let mut files = Vec::with_capacity(4);
        if let Some(null) = self.nulls.get(&key.shape) {
            files.push(null.mesh.as_path());
            files.extend(null.sym.as_deref());
        }
        if let Some(pair) = self.pairs.iter().find(|p| p.key == *key) {
            files.push(pair.mesh.as_path());
            files.push(pair.labels.as_path());
        }
        files
    }

    /// The symmetry map of the null of `shape`: its `.sym` file, or when that is
    /// absent, the mirror map of the null mesh if the null is mirror-symmetric
    /// (at least [`MIN_MIRROR_INVOLUTION`] of its vertices in 2-cycles).
    pub fn symmetry(&self, shape: u16) -> Result<Vec<u32>> {
        let e = self.null_entry(shape)?;
        if let Some(sym) = &e.sym {
            let map = io::read_labels(sym, Some(e.n_vertices))?;
            if map.len() != e.n_vertices {
                return Err(DatasetError::Mismatch {
                    file: sym.clone(),
                    reason: format!(
                        "{} entries for a null of {} vertices",
                        map.len(),
                        e.n_vertices
                    ),
                });
            }
            return Ok(map);
        }
        let mesh = io::read_mesh(&e.mesh)?;
        symmetry_of(&mesh).map_err(|reason| DatasetError::Missing {
            file: e.mesh.with_extension("sym"),
            reason: format!("no symmetry map, and the null is not mirror-symmetric: {reason}"),
        })
    }
}

/// The mirror map of a null, when it is mirror-symmetric about a coordinate
/// plane; otherwise why not.
pub fn symmetry_of(mesh: &TriMesh) -> std::result::Result<Vec<u32>, String> {
    mirror_map(mesh, None, MIN_MIRROR_INVOLUTION)
        .map(|m| m.map)
        .map_err(|e| e.to_string())
}

/// The message of a mesh-core error about `file` without its leading path (a
/// problem names its file apart): `line 12: reason`, or the reason alone.
fn reason_of(e: &mesh_core::MeshError, file: &Path) -> String {
    let msg = e.to_string();
    let Some(rest) = msg.strip_prefix(&file.display().to_string()) else {
        return msg;
    };
    let rest = rest.trim_start_matches(':');
    match rest.split_once(": ") {
        Some((line, reason)) if line.bytes().all(|b| b.is_ascii_digit()) && !line.is_empty() => {
            format!("line {line}: {reason}")
        }
        _ => rest.trim_start().to_string(),
    }
}
