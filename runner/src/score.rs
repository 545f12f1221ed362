//! `runner score`: a directory of maps computed elsewhere scored like a
//! method's runs, into a directory of its own or beside a sweep's records.

use crate::console::say;
use crate::sweep::set_threads;
use anyhow::{Context, Result, bail};
use benchmark::EvalSamples;
use benchmark::mapfile::MapFormat;
use benchmark::names::MethodName;
use benchmark::precomputed::MapDirectory;
use benchmark::sweep::{Method, Plan, RecordStore, Settings, Sweep, SweepLock};
use dataset::{Dataset, PairKey};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Arguments of `runner score`.
#[derive(clap::Args)]
pub struct ScoreArgs {
    /// The dataset the maps are of (SHREC'10 layout).
    #[arg(long)]
    data: PathBuf,
    /// The directory of map files, `PAIR.map` (for example
    /// `0002.isometry.3.map`); pairs without a file are counted as missing.
    #[arg(long)]
    maps: PathBuf,
    /// The method name the records and tables carry (letters, digits,
    /// `-`, `_`, `.`; at most 64).
    #[arg(long)]
    name: MethodName,
    /// Where records and tables go (default: `results-NAME`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Format of every map file (default: each file's header, else by points
    /// per line): dense, dense0, sparse or surface.
    #[arg(long)]
    map_format: Option<MapFormat>,
    /// Vertices of a dense map evaluated: `all` (every vertex, exactly;
    /// past the work budget a random sample with its standard error) or a
    /// count (a farthest-point sample).
    #[arg(long, default_value = "all")]
    eval_samples: EvalSamples,
    /// Geodesic engine of the evaluation: fmm, heat or dijkstra.
    #[arg(long, default_value = "fmm")]
    geodesics: geodesics::Method,
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// No tables on the terminal; only the summary line.
    #[arg(long)]
    quiet: bool,
    /// Replace records of the same name that a sweep (or a scoring of
    /// other maps) made in `--out`, and a plan of another dataset.
    #[arg(long)]
    force: bool,
}

/// The plan of scoring `name` on `pairs` of `data` into `store`: the
/// directory's own plan with the method and pairs added when it holds one
/// of the same dataset; an error, unless `force`, when it holds one of
/// another dataset, cannot be read, or holds records of `name` that were
/// made otherwise than by scoring `params`' maps.
fn score_plan(
    store: &RecordStore,
    name: &MethodName,
    params: &str,
    data: &str,
    pairs: Vec<String>,
    force: bool,
) -> Result<Plan> {
    let ours = Plan {
        data: data.to_string(),
        methods: vec![name.to_string()],
        pairs,
    };
    if force || !store.dir().join("sweep.json").exists() {
        return Ok(ours);
    }
    let mut plan = store.read_plan().context(
        "the directory's plan cannot be read; score into another directory, or give --force",
    )?;
    if plan.data != ours.data {
        bail!(
            "{}: holds a sweep of {}, not of {}; score into another directory, or give --force",
            store.dir().display(),
            plan.data,
            ours.data
        );
    }
    if let Some(other) = plan
        .methods
        .iter()
        .find(|m| name.collides(m) && *m != name.as_str())
    {
        bail!(
            "{}: holds records of `{other}`, which differs from `{name}` only in case (one folder on a case-insensitive file system)",
            store.dir().display()
        );
    }
    for p in &plan.pairs {
        let Ok(Some(record)) = store.read_checked(name, p) else {
            continue;
        };
        let made = record.provenance.as_ref().map(|p| p.method.as_str());
        if made != Some(params) {
            let made_by = match made {
                Some(m) if m.starts_with(SCORED) => "a scoring of other maps".to_string(),
                Some(_) => "a sweep".to_string(),
                None => "an older sweep (no provenance)".to_string(),
            };
            return Err(benchmark::BenchError::ScoreOverRecords {
                dir: store.dir().to_path_buf(),
                method: name.to_string(),
                made_by,
            }
            .into());
        }
    }
    if !plan.methods.iter().any(|m| m == name.as_str()) {
        plan.methods.push(name.to_string());
    }
    for p in ours.pairs {
        if !plan.pairs.contains(&p) {
            plan.pairs.push(p);
        }
    }
    Ok(plan)
}

/// How a record made by `runner score` names its method's parameters.
const SCORED: &str = "runner score: maps in ";

/// `runner score`: the maps of `--maps` scored like a method's runs.
pub fn score(a: &ScoreArgs) -> Result<()> {
    let start = Instant::now();
    set_threads(a.jobs)?;
    if !a.maps.is_dir() {
        bail!("{}: not a directory of maps", a.maps.display());
    }
    let data = Dataset::open(&a.data)?;
    let keys: Vec<PairKey> = data.pairs().iter().map(|p| p.key).collect();
    if keys.is_empty() {
        bail!("{}: no pair in the dataset", a.data.display());
    }
    let maps = MapDirectory::new(&a.name, &a.maps, a.map_format);
    let maps_dir = std::fs::canonicalize(&a.maps).unwrap_or_else(|_| a.maps.clone());
    let params = format!(
        "{SCORED}{}{}",
        maps_dir.display(),
        a.map_format
            .map_or(String::new(), |f| format!(" as {}", f.name()))
    );
    let stems: Vec<String> = keys.iter().map(|k| k.stem()).collect();
    // Files that name no pair of the dataset are reported, not scored.
    let strays = std::fs::read_dir(&a.maps)
        .with_context(|| a.maps.display().to_string())?
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            name.strip_suffix(".map")
                .is_some_and(|stem| !stems.iter().any(|s| s == stem))
        })
        .count();
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("results-{}", a.name)));
    let store = RecordStore::create(&out)?;
    let _lock = SweepLock::acquire(store.dir(), None)?;
    let plan = score_plan(
        &store,
        &a.name,
        &params,
        &a.data.display().to_string(),
        stems,
        a.force,
    )?;
    store.write_plan(&plan)?;
    let mut method = Method::new(Arc::new(maps.clone()));
    method.params = params;
    let methods = [method];
    let settings = Settings {
        eval_samples: a.eval_samples,
        geodesics: a.geodesics,
        ..Settings::default()
    };
    // Records of earlier scorings of pairs whose file is now absent would
    // be counted as this one's; they are removed.
    for k in &keys {
        if !maps.has(&k.stem()) {
            for stale in [
                store.record_path(&a.name, &k.stem())?,
                store.map_path(&a.name, &k.stem())?,
                store.errors_path(&a.name, &k.stem())?,
            ] {
                let _ = std::fs::remove_file(stale);
            }
        }
    }
    Sweep::new(&data, &methods, keys)
        .settings(settings)
        .store(&store)
        .skip(|_, k| !maps.has(&k.stem()))
        .run(&benchmark::sweep::Silent)?;
    let (tables, c) = store.write_tables(&plan)?;
    if !a.quiet {
        say!("{}", tables.to_markdown())?;
    }
    say!(
        "{} pairs: {} scored, {} failed, {} missing in {:.1} s; tables in {}{}",
        plan.pairs.len(),
        c.ok,
        c.failed,
        c.missing,
        start.elapsed().as_secs_f64(),
        out.join("tables.md").display(),
        if strays > 0 {
            format!(" ({strays} files in {} name no pair)", a.maps.display())
        } else {
            String::new()
        }
    )?;
    Ok(())
}
