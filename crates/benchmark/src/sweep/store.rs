//! A sweep's output directory: `sweep.json` (the plan), one record per
//! (method, pair) under `records/METHOD/PAIR.json`, the map each scored run
//! returned (`maps/METHOD/PAIR.map`, readable by `runner evaluate` and
//! `runner score`) with its per-point errors (`errors/METHOD/PAIR.txt`), and
//! Tables 1-6 in four formats. Every file is replaced atomically, so an
//! interrupted sweep leaves whole files only; a run's map is written before
//! its record.

use crate::error::{BenchError, Result};
use crate::mapfile;
use crate::measure::PointErrors;
use crate::tables::{Measure, Record, Status, Tables};
use dataset::PairKey;
use mesh_core::{Correspondence, MeshError};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What a sweep set out to do, stored in `sweep.json` so that the tables can
/// be rebuilt from the records alone.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The dataset directory.
    pub data: String,
    /// Methods, in table order.
    pub methods: Vec<String>,
    /// Pairs, `NNNN.class.k`.
    pub pairs: Vec<String>,
}

impl Plan {
    /// Whether every name can name its files: each method a
    /// [`MethodName`](crate::names::MethodName), no two alike but for
    /// case, each pair a stem as a dataset writes it, none twice.
    pub fn check(&self) -> std::result::Result<(), String> {
        let mut methods: Vec<crate::names::MethodName> = Vec::new();
        for m in &self.methods {
            let name = crate::names::MethodName::new(m).map_err(|e| e.to_string())?;
            if let Some(other) = methods.iter().find(|n| n.collides(m)) {
                return Err(format!(
                    "methods `{other}` and `{name}` differ only in case (one folder on a case-insensitive file system)"
                ));
            }
            methods.push(name);
        }
        let mut pairs = std::collections::HashSet::new();
        for p in &self.pairs {
            crate::names::pair_key(p).map_err(|e| e.to_string())?;
            if !pairs.insert(p.as_str()) {
                return Err(format!("pair `{p}` listed twice"));
            }
        }
        Ok(())
    }
}

/// Records counted by how they ended; `missing` are the plan's runs with no
/// record.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Scored.
    pub ok: usize,
    /// Failed.
    pub failed: usize,
    /// Timed out.
    pub timed_out: usize,
    /// Not recorded, or recorded in a file that cannot be read (those are
    /// also counted in `unreadable`).
    pub missing: usize,
    /// Record files present but unreadable (see
    /// [`RecordStore::unreadable`]).
    pub unreadable: usize,
}

impl Counts {
    /// Count one run of a plan: its record's status, or `None` for none.
    pub fn add(&mut self, status: Option<Status>) {
        match status {
            Some(Status::Ok) => self.ok += 1,
            Some(Status::Failed) => self.failed += 1,
            Some(Status::Timeout) => self.timed_out += 1,
            None => self.missing += 1,
        }
    }
}

/// The output directory of a sweep.
#[derive(Clone, Debug)]
pub struct RecordStore {
    dir: PathBuf,
}

/// What [`RecordStore::merge`] brought together.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Merged {
    /// Records in the merged store (one per run).
    pub records: usize,
    /// Runs recorded, with the same result, in more than one directory.
    pub duplicates: usize,
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> BenchError + '_ {
    move |source| {
        BenchError::Mesh(MeshError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

impl RecordStore {
    /// Use `dir` (created if absent).
    pub fn create(dir: impl Into<PathBuf>) -> Result<Self> {
        let dir = dir.into();
        if dir.exists() && !dir.is_dir() {
            return Err(BenchError::Mesh(MeshError::BadOutput {
                path: dir,
                problem: mesh_core::io::OutputProblem::NotDirectory,
            }));
        }
        std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
        Ok(Self { dir })
    }

    /// Read an existing directory (nothing is created).
    pub fn open(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where the record of `(method, pair)` lives; an error if either name
    /// cannot name a file inside the directory.
    pub fn record_path(&self, method: &str, pair: &str) -> Result<PathBuf> {
        self.run_file("records", method, pair, "json")
    }

    /// Where the map of `(method, pair)` lives.
    pub fn map_path(&self, method: &str, pair: &str) -> Result<PathBuf> {
        self.run_file("maps", method, pair, "map")
    }

    /// Where the per-point errors of `(method, pair)` live.
    pub fn errors_path(&self, method: &str, pair: &str) -> Result<PathBuf> {
        self.run_file("errors", method, pair, "txt")
    }

    /// `DIR/part/METHOD/PAIR.ext`, both names checked.
    fn run_file(&self, part: &str, method: &str, pair: &str, ext: &str) -> Result<PathBuf> {
        crate::names::run_file(&self.dir.join(part), method, pair, ext).map_err(|source| {
            BenchError::BadRunFile {
                dir: self.dir.clone(),
                source,
            }
        })
    }

    /// Store the map `c` of `(method, pair)` and its per-point errors.
    pub fn write_map(
        &self,
        method: &str,
        pair: &str,
        c: &Correspondence,
        errors: &PointErrors,
    ) -> Result<()> {
        let map = self.map_path(method, pair)?;
        let errs = self.errors_path(method, pair)?;
        for dir in [map.parent(), errs.parent()].into_iter().flatten() {
            std::fs::create_dir_all(dir).map_err(io_error(dir))?;
        }
        mapfile::save_correspondence(c, &map)?;
        mesh_core::io::write_output(&errs, |w| {
            use std::io::Write;
            writeln!(
                w,
                "# per point of {method}/{pair}.map: geodesic distance on X to its ground truth (nan: not read)"
            )?;
            for e in &errors.0 {
                writeln!(w, "{e}")?;
            }
            Ok(())
        })?;
        Ok(())
    }

    /// The stored map of `(method, pair)` and its per-point errors, `None`
    /// if the sweep kept none.
    pub fn read_map(
        &self,
        method: &str,
        pair: &str,
    ) -> Result<Option<(Correspondence, PointErrors)>> {
        let map = self.map_path(method, pair)?;
        if !map.exists() {
            return Ok(None);
        }
        let c = mapfile::read_correspondence(&map, None)?;
        let errors_path = self.errors_path(method, pair)?;
        let errors = read_errors(&errors_path)?;
        if errors.0.len() != c.pairs.len() {
            return Err(BenchError::Parse {
                path: errors_path,
                line: 0,
                reason: format!(
                    "{} errors for the {} points of its map",
                    errors.0.len(),
                    c.pairs.len()
                ),
            });
        }
        Ok(Some((c, errors)))
    }

    /// The record of `(method, pair)`, if one is stored and readable.
    pub fn read(&self, method: &str, pair: &str) -> Option<Record> {
        self.read_checked(method, pair).ok().flatten()
    }

    /// The record of `(method, pair)`: `None` if there is no file, an error
    /// naming the file if it cannot be read or is not a record of that run.
    pub fn read_checked(&self, method: &str, pair: &str) -> Result<Option<Record>> {
        let path = self.record_path(method, pair)?;
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(io_error(&path)(e)),
        };
        let record: Record = serde_json::from_str(&text).map_err(|e| BenchError::Parse {
            path: path.clone(),
            line: e.line(),
            reason: format!("not a record: {e}"),
        })?;
        record.check().map_err(|reason| BenchError::Parse {
            path: path.clone(),
            line: 0,
            reason: format!("not a record of a run: {reason}"),
        })?;
        if record.method != method || record.pair != pair {
            return Err(BenchError::Parse {
                path,
                line: 0,
                reason: format!(
                    "the record of {} on {}, not of {method} on {pair}",
                    record.method, record.pair
                ),
            });
        }
        Ok(Some(record))
    }

    /// Why each of `plan`'s record files that exists cannot be read.
    pub fn unreadable(&self, plan: &Plan) -> Vec<BenchError> {
        let mut errors = Vec::new();
        for m in &plan.methods {
            for p in &plan.pairs {
                if let Err(e) = self.read_checked(m, p) {
                    errors.push(e);
                }
            }
        }
        errors
    }

    /// Store `record`, replacing any earlier one.
    pub fn write(&self, record: &Record) -> Result<()> {
        write_json(&self.record_path(&record.method, &record.pair)?, record)
    }

    /// Store the plan.
    pub fn write_plan(&self, plan: &Plan) -> Result<()> {
        let path = self.dir.join("sweep.json");
        plan.check().map_err(|reason| BenchError::Parse {
            path,
            line: 0,
            reason,
        })?;
        write_json(&self.dir.join("sweep.json"), plan)
    }

    /// The stored plan.
    pub fn read_plan(&self) -> Result<Plan> {
        let path = self.dir.join("sweep.json");
        let text = std::fs::read_to_string(&path).map_err(io_error(&path))?;
        let plan: Plan = serde_json::from_str(&text).map_err(|e| BenchError::Parse {
            path: path.clone(),
            line: e.line(),
            reason: e.to_string(),
        })?;
        plan.check().map_err(|reason| BenchError::Parse {
            path,
            line: 0,
            reason,
        })?;
        Ok(plan)
    }

    /// Rebuild the tables of `plan` from the stored records, write them in
    /// every format, and count the records.
    pub fn write_tables(&self, plan: &Plan) -> Result<(Tables, Counts)> {
        let (tables, counts) = self.tables(plan, Measure::D);
        self.write_table_files(&tables)?;
        Ok((tables, counts))
    }

    /// The tables of `plan` in the reading `measure`, from the stored
    /// records, and the records counted.
    pub fn tables(&self, plan: &Plan, measure: Measure) -> (Tables, Counts) {
        let mut records = Vec::new();
        let mut counts = Counts::default();
        for m in &plan.methods {
            for p in &plan.pairs {
                let record = self.read_checked(m, p);
                if record.is_err() {
                    counts.unreadable += 1;
                }
                let record = record.ok().flatten();
                counts.add(record.as_ref().map(|r| r.status));
                records.extend(record);
            }
        }
        let expected: Vec<PairKey> = plan.pairs.iter().filter_map(|p| p.parse().ok()).collect();
        let tables = Tables::with_measure(&records, &plan.methods, &expected, measure);
        (tables, counts)
    }

    /// Merge the records of `sources` (with their maps and per-point
    /// errors) into this store, as shards of one sweep or parts of a sweep
    /// run apart: the plan is the union of theirs (data of the first;
    /// methods and pairs in the order first met) and each run's record is
    /// the first directory's that holds it. A run recorded in two
    /// directories must have the same result (status, message and score;
    /// its time may differ): otherwise nothing is written and the error
    /// names both. Returns the merged plan; the tables are then
    /// [`RecordStore::write_tables`]'s.
    pub fn merge(&self, sources: &[RecordStore]) -> Result<(Plan, Merged)> {
        let plans: Vec<Plan> = sources
            .iter()
            .map(|s| s.read_plan())
            .collect::<Result<_>>()?;
        let mut plan = Plan {
            data: plans.first().map(|p| p.data.clone()).unwrap_or_default(),
            methods: Vec::new(),
            pairs: Vec::new(),
        };
        for p in &plans {
            for m in &p.methods {
                if !plan.methods.contains(m) {
                    plan.methods.push(m.clone());
                }
            }
            for pair in &p.pairs {
                if !plan.pairs.contains(pair) {
                    plan.pairs.push(pair.clone());
                }
            }
        }
        // Every record read and checked before anything is written.
        let mut chosen: Vec<(usize, Record)> = Vec::new();
        let mut merged = Merged::default();
        for m in &plan.methods {
            for pair in &plan.pairs {
                let mut first: Option<(usize, Record)> = None;
                for (i, source) in sources.iter().enumerate() {
                    let Some(r) = source.read(m, pair) else {
                        continue;
                    };
                    match &first {
                        None => first = Some((i, r)),
                        Some((j, kept)) => {
                            if result_of(kept) != result_of(&r) {
                                return Err(BenchError::RecordConflict {
                                    method: m.clone(),
                                    pair: pair.clone(),
                                    first: sources[*j].dir.clone(),
                                    second: source.dir.clone(),
                                });
                            }
                            merged.duplicates += 1;
                        }
                    }
                }
                chosen.extend(first);
            }
        }
        std::fs::create_dir_all(&self.dir).map_err(io_error(&self.dir))?;
        let here = std::fs::canonicalize(&self.dir).ok();
        let is_here: Vec<bool> = sources
            .iter()
            .map(|s| std::fs::canonicalize(&s.dir).ok() == here)
            .collect();
        for (i, record) in &chosen {
            let source = &sources[*i];
            if is_here[*i] {
                continue;
            }
            // The map and its errors before the record, as a sweep writes them.
            for (from, to) in [
                (
                    source.map_path(&record.method, &record.pair)?,
                    self.map_path(&record.method, &record.pair)?,
                ),
                (
                    source.errors_path(&record.method, &record.pair)?,
                    self.errors_path(&record.method, &record.pair)?,
                ),
            ] {
                if from.is_file() {
                    copy_file(&from, &to)?;
                }
            }
            self.write(record)?;
        }
        merged.records = chosen.len();
        self.write_plan(&plan)?;
        Ok((plan, merged))
    }

    /// Write `tables` as `tables.md`, `.csv`, `.tex` and `.json`.
    fn write_table_files(&self, tables: &Tables) -> Result<()> {
        let json = serde_json::to_string_pretty(&tables).map_err(|source| BenchError::Json {
            path: self.dir.join("tables.json"),
            source,
        })?;
        for (name, text) in [
            ("tables.md", tables.to_markdown()),
            ("tables.csv", tables.to_csv()),
            ("tables.tex", tables.to_latex()),
            ("tables.json", json + "\n"),
        ] {
            mesh_core::io::write_output(&self.dir.join(name), |w| {
                use std::io::Write;
                w.write_all(text.as_bytes())
            })?;
        }
        Ok(())
    }
}

/// What a run's record says of its result, for comparing two records of
/// one run: status, message and score (NaN readings compare equal).
fn result_of(r: &Record) -> serde_json::Value {
    serde_json::json!([r.status, r.message, r.score])
}

/// Copy `from` onto `to` atomically (directories created).
fn copy_file(from: &Path, to: &Path) -> Result<()> {
    if let Some(dir) = to.parent() {
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    }
    let mut input = std::fs::File::open(from).map_err(io_error(from))?;
    mesh_core::io::write_output(to, |w| std::io::copy(&mut input, w).map(|_| ()))?;
    Ok(())
}

/// A per-point errors file: one number (or `nan`) per line, `#` comments.
fn read_errors(path: &Path) -> Result<PointErrors> {
    let text = std::fs::read_to_string(path).map_err(io_error(path))?;
    let mut errors = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let e: f32 = line.parse().map_err(|_| BenchError::Parse {
            path: path.to_path_buf(),
            line: i + 1,
            reason: format!("`{line}` is not a number"),
        })?;
        errors.push(e);
    }
    Ok(PointErrors(errors))
}

/// Write `value` as pretty JSON to `path` (atomically, directories created).
fn write_json(path: &Path, value: &impl Serialize) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    }
    let text = serde_json::to_string_pretty(value).map_err(|source| BenchError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    mesh_core::io::write_output(path, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())?;
        w.write_all(b"\n")
    })?;
    Ok(())
}
