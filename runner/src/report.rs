//! `runner report` (the HTML report of a sweep's records) and `runner
//! render-map` (the pictures of one map), both drawn by the `report` crate.

use crate::console::note;
use anyhow::{Context, Result, bail};
use benchmark::sweep::RecordStore;
use benchmark::{Evaluator, FieldCache, mapfile};
use mesh_core::io;
use report::pictures::NullScene;
use report::render::{Axis, View, render_row};
use report::{ReportOptions, write_report};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `runner report`.
#[derive(clap::Args)]
pub struct ReportArgs {
    /// The output directory of a sweep (or of `runner score`).
    #[arg(long, default_value = "results")]
    results: PathBuf,
    /// The page to write (default RESULTS/report.html); `curves/`,
    /// `curves.csv` and `pictures/` are written beside it.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The dataset, if not where the sweep found it.
    #[arg(long)]
    data: Option<PathBuf>,
    /// The shapes' up axis (x, y or z; default: found from each null).
    #[arg(long)]
    up: Option<Axis>,
}

pub fn report(a: &ReportArgs) -> Result<serde_json::Value> {
    let start = Instant::now();
    if !a.results.is_dir() {
        bail!("{}: not a directory of results", a.results.display());
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| a.results.join("report.html"));
    io::Output::resolve(&out)?;
    let store = RecordStore::open(&a.results);
    let options = ReportOptions {
        data: a.data.clone(),
        up: a.up,
    };
    let s = write_report(&store, &out, &options)?;
    if let Some(why) = &s.no_pictures {
        note!("warning: no pictures: {why}");
    }
    Ok(serde_json::json!({
        "html": s.html.display().to_string(),
        "html_bytes": s.html_bytes,
        "records": s.records,
        "pictures": s.pictures,
        "missing": s.missing,
        "seconds": start.elapsed().as_secs_f64(),
    }))
}

/// Arguments of `runner render-map`.
#[derive(clap::Args)]
pub struct RenderMapArgs {
    /// The null shape X.
    #[arg(long)]
    null: PathBuf,
    /// The target shape Y.
    #[arg(long)]
    target: PathBuf,
    /// The map from Y to X (any format `runner evaluate` reads).
    #[arg(long)]
    map: PathBuf,
    /// Format of the map (default: its header, else by points per line).
    #[arg(long)]
    map_format: Option<mapfile::MapFormat>,
    /// The ground truth (a `.labels` file of Y): adds the picture of each
    /// point's error.
    #[arg(long)]
    labels: Option<PathBuf>,
    /// The null's symmetry map (a `.labels` file of X), for the symmetric
    /// reading of the error; without it, the null's mirror map under
    /// `x -> -x` if it has one (as a dataset without `.sym` files), else the
    /// direct reading only.
    #[arg(long, requires = "labels")]
    symmetry: Option<PathBuf>,
    /// The shapes' up axis (x, y or z; default: found from the null).
    #[arg(long)]
    up: Option<Axis>,
    /// Picture height in pixels.
    #[arg(long, default_value_t = report::pictures::FULL_HEIGHT)]
    height: usize,
    /// The PNG to write.
    #[arg(long)]
    out: PathBuf,
}

pub fn render_map(a: &RenderMapArgs) -> Result<serde_json::Value> {
    io::Output::resolve(&a.out)?;
    let null = io::read_mesh(&a.null)?;
    let y = io::read_mesh(&a.target)?;
    let map = mapfile::read_map_file(&a.map, a.map_format)?;
    map.check(&y, &null)?;
    let c = map.correspondence;
    let errors = match &a.labels {
        None => None,
        Some(path) => {
            let labels = io::read_labels(path, Some(null.n_vertices()))?;
            let sym = match &a.symmetry {
                Some(s) => io::read_labels(s, Some(null.n_vertices()))?,
                None => dataset::layout::symmetry_of(&null)
                    .unwrap_or_else(|_| (0..null.n_vertices() as u32).collect()),
            };
            let fields = FieldCache::new(
                &null,
                geodesics::Method::Fmm,
                benchmark::fields::DEFAULT_BUDGET,
            )?;
            let e = Evaluator::new(null.clone(), sym, fields)?;
            let (score, errors) = e
                .score_pair_with_errors(&y, &labels, &[&c], benchmark::EvalSamples::All)?
                .pop()
                .context("nothing scored")?
                .with_context(|| a.map.display().to_string())?;
            Some((score, errors))
        }
    };
    let view = View::of_null(&null, a.up);
    let scene = NullScene::new(null, view);
    let panels = scene.panels(&y, &c, errors.as_ref().map(|(_, e)| e.0.as_slice()));
    let picture = render_row(&panels, &scene.view, a.height.clamp(32, 4096));
    picture.save(&a.out)?;
    Ok(serde_json::json!({
        "out": a.out.display().to_string(),
        "width": picture.width,
        "height": picture.height,
        "d": errors.as_ref().map(|(s, _)| s.d),
    }))
}
