//! The sweep's command line: the methods, the dataset and the selection
//! of pairs, handed to the executor ([`benchmark::sweep`]), with a progress
//! bar as its observer; then Tables 1-6 and the summary line. `runner
//! tables` rebuilds the tables from a sweep's records, `runner score`
//! scores a directory of maps computed elsewhere the same way
//! ([`crate::score`]).

use crate::console::{note, say};
use crate::generate::{DEFAULT_SEED, DEFAULT_VERTICES, cache_root, ensure_default};
use crate::methods::Catalog;
use anyhow::{Context, Result, bail};
use benchmark::EvalSamples;
use benchmark::sweep::{Method, Observer, Plan, RecordStore, Settings, Shard, Sweep, SweepLock};
use benchmark::tables::{Measure, Record};
use dataset::{Class, Dataset, PairKey};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Arguments of the sweep (the runner without a subcommand).
#[derive(clap::Args, Clone, Debug)]
pub struct SweepArgs {
    /// Run every registered method.
    #[arg(long)]
    pub all_methods: bool,
    /// Methods to run, comma-separated (sm1, sm2, ..., or names from
    /// `--methods-file`).
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<String>,
    /// A TOML file of more methods (variants of built-in ones, external
    /// programs); they join the sweep unless `--methods` names some of them,
    /// then only those run. See docs/architecture.md.
    #[arg(long)]
    pub methods_file: Option<PathBuf>,
    /// A dataset in the SHREC'10 layout; without it, the embedded default
    /// dataset (generated into the cache on first use).
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Cache directory of the default dataset.
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Where records and tables go.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Shapes to run (ids), comma-separated; default all.
    #[arg(long, value_delimiter = ',')]
    pub shapes: Vec<u16>,
    /// Classes to run, comma-separated; default all.
    #[arg(long, value_delimiter = ',')]
    pub classes: Vec<Class>,
    /// Strengths to run, comma-separated; default 1..5.
    #[arg(long, value_delimiter = ',')]
    pub strengths: Vec<u8>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Pairs run at the same time, each method parallel inside (one pair
    /// at a time leaves a third of two cores idle: the methods' serial parts).
    #[arg(long, default_value_t = 2)]
    pub pairs_at_once: usize,
    /// Seed of the default dataset.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Version of the default dataset's creatures (1: the first biped,
    /// nearly symmetric front to back; 2: the biped with a front).
    #[arg(long, default_value_t = creatures::Version::default())]
    pub dataset_version: creatures::Version,
    /// Vertices of a dense map evaluated: `all` (every vertex, exactly;
    /// past the work budget a random sample with its standard error) or a
    /// count (a farthest-point sample).
    #[arg(long, default_value = "all")]
    pub eval_samples: EvalSamples,
    /// Geodesic engine of the evaluation: fmm, heat or dijkstra.
    #[arg(long, default_value = "fmm")]
    pub geodesics: geodesics::Method,
    /// Skip the (method, pair) runs already recorded in the output
    /// directory under the same settings (dataset files, measure, method
    /// parameters, program); records made under others stop the sweep
    /// before it starts, unless `--force`.
    #[arg(long)]
    pub resume: bool,
    /// With `--resume`, run again the recorded runs made under other
    /// settings (their records are replaced).
    #[arg(long, requires = "resume")]
    pub force: bool,
    /// Do not keep each run's map and per-point errors (`maps/`, `errors/`:
    /// what `runner report` draws).
    #[arg(long)]
    pub no_maps: bool,
    /// Seconds a method may take on one pair before it is recorded as timed
    /// out (positive, at most 1e7).
    #[arg(long, allow_negative_numbers = true, value_parser = crate::methods::parse_pair_timeout)]
    pub pair_timeout: Option<f64>,
    /// No progress bar and no tables on the terminal; only the summary line.
    #[arg(long)]
    pub quiet: bool,
    /// Exit with code 1 if any run failed or timed out, a record cannot be
    /// read, or a file of the dataset cannot be used.
    #[arg(long)]
    pub strict: bool,
    /// Run only shard I of N (1-based, e.g. `2/3`): the (method, pair) runs
    /// are split by a stable hash of their names, so N processes (a Slurm
    /// array, a workflow's jobs) share the sweep, into one output directory
    /// or each into its own; `runner tables --results DIR...` merges them.
    #[arg(long)]
    pub shard: Option<Shard>,
}

/// The progress bar as the executor's observer.
struct Progress(ProgressBar);

impl Observer for Progress {
    fn planned(&self, runs: usize) {
        self.0.set_length(runs as u64);
    }

    fn skipped(&self, runs: usize) {
        self.0.inc(runs as u64);
    }

    fn preparing(&self, shape: u16) {
        self.0.set_message(format!("shape {shape:04}: preparing"));
    }

    fn running(&self, method: &str, pair: &PairKey) {
        self.0.set_message(format!("{} {method}", pair.stem()));
    }

    fn unreadable(&self, count: usize, first: &benchmark::BenchError) {
        self.0.suspend(|| {
            note!("note: {count} record files cannot be read and are run again; the first: {first}")
        });
    }

    fn recorded(&self, _record: &Record) {
        self.0.inc(1);
    }
}

fn progress_bar(quiet: bool) -> ProgressBar {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(0)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} runs  {msg}  [{elapsed} elapsed, {eta} left]",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Peak resident memory of this process, from /proc (Linux), in MB.
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

pub(crate) fn set_threads(jobs: Option<usize>) -> Result<()> {
    if let Some(j) = jobs {
        rayon::ThreadPoolBuilder::new()
            .num_threads(j.max(1))
            .build_global()
            .context("--jobs")?;
    }
    Ok(())
}

/// The whole sweep; returns the process's exit code.
pub fn run(a: &SweepArgs) -> Result<u8> {
    let start = Instant::now();
    set_threads(a.jobs)?;
    let catalog = Catalog::new(
        a.methods_file.as_deref(),
        a.pair_timeout,
        cache_root(a.cache.as_deref()),
    )?;
    let names = catalog.select(a.all_methods, &a.methods)?;
    // Every method is built, and so validated, before anything runs.
    let methods: Vec<Method> = names
        .iter()
        .map(|n| catalog.method(n))
        .collect::<Result<_>>()?;
    // The output directory is checked and held before any work.
    let store = RecordStore::create(&a.out)?;
    let _lock = SweepLock::acquire(store.dir(), a.shard)?;
    let data_dir = match &a.data {
        Some(d) => d.clone(),
        None => {
            let (dir, made) = ensure_default(
                a.cache.as_deref(),
                &creatures::CreatureParams {
                    vertices: DEFAULT_VERTICES,
                    seed: a.seed,
                    version: a.dataset_version,
                },
            )?;
            if !a.quiet {
                note!(
                    "default dataset: {} ({})",
                    dir.display(),
                    if made {
                        "generated now"
                    } else {
                        "from the cache"
                    }
                );
            }
            dir
        }
    };
    let data = Dataset::open(&data_dir)?;
    if !a.quiet && !data.problems().is_empty() {
        note!(
            "{}: {} files cannot be used (runner dataset-info lists them)",
            data_dir.display(),
            data.problems().len()
        );
    }
    let selected: Vec<PairKey> = data
        .pairs()
        .iter()
        .map(|p| p.key)
        .filter(|k| a.shapes.is_empty() || a.shapes.contains(&k.shape))
        .filter(|k| a.classes.is_empty() || a.classes.contains(&k.class))
        .filter(|k| a.strengths.is_empty() || a.strengths.contains(&k.strength))
        .collect();
    if selected.is_empty() {
        bail!("{}: no pair matches the selection", data_dir.display());
    }
    let plan = Plan {
        data: data_dir.display().to_string(),
        methods: names.clone(),
        pairs: selected.iter().map(|k| k.stem()).collect(),
    };
    let settings = Settings {
        eval_samples: a.eval_samples,
        geodesics: a.geodesics,
        pairs_at_once: a.pairs_at_once,
        resume: a.resume,
        force: a.force,
        keep_maps: !a.no_maps,
        ..Settings::default()
    };
    let progress = Progress(progress_bar(a.quiet));
    // The plan goes in once the sweep is known to start (a refused resume
    // leaves the directory's plan as it was).
    let mut sweep = Sweep::new(&data, &methods, selected)
        .settings(settings)
        .store(&store)
        .plan(&plan);
    if let Some(shard) = a.shard {
        let names = names.clone();
        sweep = sweep.skip(move |i, k| !shard.owns(&names[i], &k.stem()));
    }
    let signals = Signals::register()?;
    sweep = sweep.interrupt(signals.interrupt.clone());
    sweep.run(&progress)?;
    progress.0.finish_and_clear();
    let (tables, mut counts) = store.write_tables(&plan)?;
    if let Some(code) = signals.exit_code() {
        note!(
            "interrupted: {} runs recorded in {}, the running ones stopped; run the same command with --resume to finish",
            counts.ok + counts.failed + counts.timed_out,
            a.out.display()
        );
        return Ok(code);
    }
    if let Some(shard) = a.shard {
        // The shard's own runs (a shared directory holds the others' too).
        counts = shard_counts(&store, &plan, shard);
        say!(
            "shard {shard}: {} of the sweep's {} runs",
            counts.ok + counts.failed + counts.timed_out + counts.missing,
            plan.pairs.len() * plan.methods.len()
        )?;
    } else if !a.quiet {
        say!("{}", tables.to_markdown())?;
    }
    let estimated = match tables.estimated_pairs() {
        0 => String::new(),
        n => format!(" ({n} scored by a sample estimate, `~` in the tables)"),
    };
    say!(
        "{} pairs x {} methods: {} scored, {} failed, {} timed out{estimated} in {:.1} s; tables in {} (peak memory {})",
        plan.pairs.len(),
        plan.methods.len(),
        counts.ok,
        counts.failed,
        counts.timed_out,
        start.elapsed().as_secs_f64(),
        a.out.join("tables.md").display(),
        peak_memory_mb().map_or("unknown".into(), |m| format!("{m:.0} MB")),
    )?;
    warn_unreadable(&store, &plan, counts);
    let unusable_files = data.problems().len();
    if a.strict && unusable_files > 0 {
        note!(
            "--strict: {unusable_files} files of {} cannot be used (runner dataset-info lists them)",
            data_dir.display()
        );
    }
    let faults = counts.failed + counts.timed_out + counts.unreadable + unusable_files;
    Ok(if a.strict && faults > 0 { 1 } else { 0 })
}

/// SIGINT (Ctrl-C) and SIGTERM (`timeout`, Slurm's `scancel`) to a sweep:
/// the first sets `interrupt`, which stops the running methods (an
/// external program's whole group killed, its directory removed) and
/// every run not yet started; a second ends the process at once.
struct Signals {
    interrupt: Arc<std::sync::atomic::AtomicBool>,
    terminated: Arc<std::sync::atomic::AtomicBool>,
}

impl Signals {
    fn register() -> Result<Self> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let interrupt = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let terminated = Arc::new(std::sync::atomic::AtomicBool::new(false));
        for signal in [SIGINT, SIGTERM] {
            // Registered first, so it sees the flag as the earlier signal
            // left it: the second signal exits.
            signal_hook::flag::register_conditional_shutdown(
                signal,
                128 + signal,
                interrupt.clone(),
            )
            .context("installing a signal handler")?;
            signal_hook::flag::register(signal, interrupt.clone())
                .context("installing a signal handler")?;
        }
        signal_hook::flag::register(SIGTERM, terminated.clone())
            .context("installing a signal handler")?;
        Ok(Self {
            interrupt,
            terminated,
        })
    }

    /// The exit code of an interrupted sweep (a shell's 128 + signal), or
    /// `None` if no signal came.
    fn exit_code(&self) -> Option<u8> {
        use std::sync::atomic::Ordering;
        if !self.interrupt.load(Ordering::Relaxed) {
            return None;
        }
        Some(if self.terminated.load(Ordering::Relaxed) {
            143
        } else {
            130
        })
    }
}

/// Say that record files could not be read (they count as missing), and
/// why the first could not.
fn warn_unreadable(store: &RecordStore, plan: &Plan, counts: benchmark::sweep::Counts) {
    if counts.unreadable == 0 {
        return;
    }
    let first = store
        .unreadable(plan)
        .first()
        .map_or(String::new(), |e| format!("; the first: {e}"));
    note!(
        "warning: {} record files cannot be read and count as missing{first}",
        counts.unreadable
    );
}

/// The records of `shard`'s runs of `plan`, counted.
fn shard_counts(store: &RecordStore, plan: &Plan, shard: Shard) -> benchmark::sweep::Counts {
    let mut c = benchmark::sweep::Counts::default();
    for m in &plan.methods {
        for p in plan.pairs.iter().filter(|p| shard.owns(m, p)) {
            c.add(store.read(m, p).map(|r| r.status));
        }
    }
    c
}

/// `runner tables --results DIR... [--out DIR] [--measure M]`: the tables
/// in `D` written again (into the one directory, or with several merged
/// into `--out` with their records and maps), printed in `measure`.
pub fn tables(results: &[PathBuf], out: Option<&Path>, measure: Measure) -> Result<()> {
    let (store, plan) = match (results, out) {
        ([one], o) if o.is_none_or(|o| same_dir(one, o)) => {
            let store = RecordStore::open(one);
            let plan = store.read_plan()?;
            (store, plan)
        }
        (_, None) => bail!(
            "merging {} result directories needs --out DIR for the merged records and tables",
            results.len()
        ),
        (_, Some(o)) => {
            let sources: Vec<RecordStore> = results.iter().map(RecordStore::open).collect();
            let store = RecordStore::create(o)?;
            let _lock = SweepLock::acquire(store.dir(), None)?;
            let (plan, merged) = store.merge(&sources)?;
            say!(
                "merged {} directories into {}: {} records ({} runs recorded in more than one, with the same result)",
                results.len(),
                o.display(),
                merged.records,
                merged.duplicates
            )?;
            (store, plan)
        }
    };
    let results = store.dir().to_path_buf();
    let (tables, c) = store.write_tables(&plan)?;
    let shown = if measure == Measure::D {
        tables
    } else {
        store.tables(&plan, measure).0
    };
    say!("{}", shown.to_markdown())?;
    warn_unreadable(&store, &plan, c);
    say!(
        "{} scored, {} failed, {} timed out, {} missing; tables in {}",
        c.ok,
        c.failed,
        c.timed_out,
        c.missing,
        results.join("tables.md").display()
    )?;
    Ok(())
}

/// Whether `a` and `b` name one directory (both existing).
fn same_dir(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}
