//! The report of a sweep: what people look at to judge correspondences.
//!
//! [`write_report`] reads a sweep's output directory (its plan, records and
//! kept maps, [`benchmark::sweep::RecordStore`]) and writes one offline HTML
//! page with
//! - Tables 1-6 in the paper's `D`, and the normalized readings;
//! - cumulative error curves ([`curves`]): one plot per class with one line
//!   per method, and one over every pair, inline as SVG and beside the page
//!   as `curves/NAME.svg` and `curves.csv`;
//! - for each method and class, its pairs worst first, each with a picture
//!   ([`pictures`]): the null coloured by a smooth function of position, the
//!   target coloured through the map (colour transfer), the target coloured
//!   by each point's error on a fixed scale ([`colour::ErrorScale`]). The
//!   thumbnails are inline; a click opens the full-size picture
//!   `pictures/METHOD/PAIR.png` beside the page. Sparse maps are drawn as
//!   balls at the matched points;
//! - every failed, timed-out or missing run with its message.
//!
//! Pictures come from [`render`], a software rasterizer (z-buffer, Lambert
//! shading) with one camera per null ([`render::View`]).

pub mod colour;
pub mod curves;
mod error;
mod html;
pub mod pictures;
pub mod render;

pub use error::{ReportError, Result};

use crate::pictures::NullScene;
use crate::render::{Axis, View};
use benchmark::sweep::{Plan, RecordStore};
use benchmark::tables::{Measure, Record, Status, Tables};
use dataset::{Dataset, PairKey};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How a report is made.
#[derive(Clone, Debug, Default)]
pub struct ReportOptions {
    /// The dataset (default: the one the sweep's plan names).
    pub data: Option<PathBuf>,
    /// The up axis of the shapes (default: found from each null,
    /// [`View::of_null`]).
    pub up: Option<Axis>,
}

/// The picture of one scored run, as the page shows it.
#[derive(Clone, Debug)]
pub(crate) enum RunPicture {
    /// The thumbnail (PNG bytes) and the full-size file, relative to the page.
    Drawn { thumb: Vec<u8>, full: String },
    /// Why there is none.
    Absent(String),
}

/// What a report holds, for the caller to print.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportSummary {
    /// The page.
    pub html: PathBuf,
    /// Its size in bytes.
    pub html_bytes: u64,
    /// Records shown.
    pub records: usize,
    /// Scored runs drawn.
    pub pictures: usize,
    /// Runs of the plan with no record.
    pub missing: usize,
    /// Why no picture could be drawn at all (the dataset unreadable), if so.
    pub no_pictures: Option<String>,
}

/// Everything the page is made of.
pub(crate) struct Contents<'a> {
    pub plan: &'a Plan,
    pub records: &'a [Record],
    /// Runs without a usable record, with why the record cannot be read
    /// where there is one.
    pub missing: &'a [(String, String, Option<String>)],
    pub tables: Vec<Tables>,
    pub plots: Vec<(curves::CurvePlot, String)>,
    pub pictures: &'a BTreeMap<(String, String), RunPicture>,
    pub no_pictures: Option<&'a str>,
}

/// Write the report of the sweep in `store` to `html` (with `curves/`,
/// `curves.csv` and `pictures/` beside it).
pub fn write_report(
    store: &RecordStore,
    html: &Path,
    options: &ReportOptions,
) -> Result<ReportSummary> {
    let plan = store.read_plan().map_err(|e| ReportError::Results {
        path: store.dir().to_path_buf(),
        reason: format!("not the output of a sweep or of `runner score` ({e})"),
    })?;
    let mut records = Vec::new();
    let mut missing = Vec::new();
    for m in &plan.methods {
        for p in &plan.pairs {
            match store.read_checked(m, p) {
                Ok(Some(r)) => records.push(r),
                Ok(None) => missing.push((m.clone(), p.clone(), None)),
                Err(e) => missing.push((m.clone(), p.clone(), Some(e.to_string()))),
            }
        }
    }
    let dir = html.parent().unwrap_or(Path::new("."));
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let tables: Vec<Tables> = Measure::ALL
        .iter()
        .map(|&m| store.tables(&plan, m).0)
        .collect();
    let plots = write_curves(dir, &records, &plan.methods)?;
    let data = options
        .data
        .clone()
        .unwrap_or_else(|| PathBuf::from(&plan.data));
    let (pictures, no_pictures) = match Dataset::open(&data) {
        Ok(dataset) => (draw_runs(store, &dataset, &records, dir, options.up)?, None),
        Err(e) => (BTreeMap::new(), Some(e.to_string())),
    };
    let page = html::page(&Contents {
        plan: &plan,
        records: &records,
        missing: &missing,
        tables,
        plots,
        pictures: &pictures,
        no_pictures: no_pictures.as_deref(),
    });
    mesh_core::io::write_output(html, |w| {
        use std::io::Write;
        w.write_all(page.as_bytes())
    })?;
    Ok(ReportSummary {
        html: html.to_path_buf(),
        html_bytes: page.len() as u64,
        records: records.len(),
        pictures: pictures
            .values()
            .filter(|p| matches!(p, RunPicture::Drawn { .. }))
            .count(),
        missing: missing.len(),
        no_pictures,
    })
}

/// Write `curves/NAME.svg` and `curves.csv` into `dir`; the plots with their
/// SVG text.
fn write_curves(
    dir: &Path,
    records: &[Record],
    methods: &[String],
) -> Result<Vec<(curves::CurvePlot, String)>> {
    let plots = curves::curve_plots(records, methods);
    let curves_dir = dir.join("curves");
    std::fs::create_dir_all(&curves_dir).map_err(|source| mesh_core::MeshError::Io {
        path: curves_dir.clone(),
        source,
    })?;
    let mut out = Vec::new();
    for plot in plots.iter() {
        let svg = curves::to_svg(plot, 480, 360)?;
        write_text(&curves_dir.join(format!("{}.svg", plot.name)), &svg)?;
        out.push((plot.clone(), svg));
    }
    write_text(&dir.join("curves.csv"), &curves::to_csv(&plots))?;
    Ok(out)
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    mesh_core::io::write_output(path, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())
    })?;
    Ok(())
}

/// The file of a run's full-size picture, relative to the page; `None`
/// if the names cannot name a file inside `pictures/` (they come from a
/// results directory, which anyone can write).
pub fn picture_file(method: &str, pair: &str) -> Option<String> {
    benchmark::names::run_file(Path::new("pictures"), method, pair, "png")
        .ok()
        .map(|p| p.to_string_lossy().into_owned())
}

/// Draw every scored run: each null's scene once, each target once, its
/// methods' pictures in parallel.
fn draw_runs(
    store: &RecordStore,
    data: &Dataset,
    records: &[Record],
    dir: &Path,
    up: Option<Axis>,
) -> Result<BTreeMap<(String, String), RunPicture>> {
    let mut by_pair: BTreeMap<PairKey, Vec<&Record>> = BTreeMap::new();
    for r in records.iter().filter(|r| r.status == Status::Ok) {
        if let Some(k) = r.key() {
            by_pair.entry(k).or_default().push(r);
        }
    }
    let mut out = BTreeMap::new();
    let mut shapes: Vec<u16> = by_pair.keys().map(|k| k.shape).collect();
    shapes.dedup();
    for shape in shapes {
        let scene = match data.null_mesh(shape) {
            Ok(null) => {
                let view = View::of_null(&null, up);
                Ok(NullScene::new(null, view))
            }
            Err(e) => Err(e.to_string()),
        };
        let pairs: Vec<(&PairKey, &Vec<&Record>)> =
            by_pair.iter().filter(|(k, _)| k.shape == shape).collect();
        let drawn: Vec<Vec<((String, String), RunPicture)>> = pairs
            .par_iter()
            .map(|(key, runs)| draw_pair(store, data, scene.as_ref(), key, runs, dir))
            .collect::<Result<_>>()?;
        out.extend(drawn.into_iter().flatten());
    }
    Ok(out)
}

/// The pictures of every run of one pair.
fn draw_pair(
    store: &RecordStore,
    data: &Dataset,
    scene: std::result::Result<&NullScene, &String>,
    key: &PairKey,
    runs: &[&Record],
    dir: &Path,
) -> Result<Vec<((String, String), RunPicture)>> {
    let id = |r: &Record| (r.method.clone(), r.pair.clone());
    let absent = |why: String| -> Vec<_> {
        runs.iter()
            .map(|r| (id(r), RunPicture::Absent(why.clone())))
            .collect()
    };
    let scene = match scene {
        Ok(s) => s,
        Err(e) => return Ok(absent(e.clone())),
    };
    let y = match data.load(key) {
        Ok(pair) => pair.mesh,
        Err(e) => return Ok(absent(e.to_string())),
    };
    let mut out = Vec::new();
    for r in runs {
        let picture = match store.read_map(&r.method, &r.pair) {
            Ok(None) => RunPicture::Absent("no map kept (swept with --no-maps)".into()),
            Err(e) => RunPicture::Absent(e.to_string()),
            Ok(Some((c, errors))) => match c.validate(&y, &scene.mesh) {
                Err(e) => RunPicture::Absent(format!("the kept map does not fit the pair: {e}")),
                Ok(()) => {
                    let Some(file) = picture_file(&r.method, &r.pair) else {
                        out.push((
                            id(r),
                            RunPicture::Absent("its names cannot name a file".into()),
                        ));
                        continue;
                    };
                    let (full, thumb) = scene.pictures(&y, &c, Some(&errors.0));
                    let path = dir.join(&file);
                    if let Some(parent) = path.parent() {
                        std::fs::create_dir_all(parent).map_err(|source| {
                            mesh_core::MeshError::Io {
                                path: parent.to_path_buf(),
                                source,
                            }
                        })?;
                    }
                    full.save(&path)?;
                    RunPicture::Drawn {
                        thumb: thumb.to_png(),
                        full: file,
                    }
                }
            },
        };
        out.push((id(r), picture));
    }
    Ok(out)
}
