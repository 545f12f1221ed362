//! The sweep: every selected pair of a dataset times every selected method,
//! evaluated with the paper's measure, one record per (method, pair) written
//! as soon as it is done, then Tables 1-6.
//!
//! Work is scheduled by null shape: each null is loaded, prepared by every
//! method (eigenvectors, factorizations) and given one field cache, its pairs
//! run `--pairs-at-once` at a time (default 2; each method parallel inside),
//! and it is dropped before the next null, so memory holds one null's
//! precomputation at a time. A method that fails, panics or overruns
//! `--pair-timeout` on a pair is recorded with its message and the sweep goes
//! on; `--resume` skips what is recorded, so an interrupted sweep loses nothing
//! written and ends with the same tables.

use crate::generate::{DEFAULT_SEED, DEFAULT_VERTICES, ensure_default};
use crate::methods;
use anyhow::{Context, Result, bail};
use benchmark::tables::{Record, Status, Tables};
use benchmark::{EvalSamples, Evaluator, FieldCache};
use dataset::{Class, Dataset, PairKey};
use indicatif::{ProgressBar, ProgressStyle};
use mesh_core::{Correspondence, Matcher, Shape};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Arguments of the sweep (the runner without a subcommand).
#[derive(clap::Args, Clone, Debug)]
pub struct SweepArgs {
    /// Run every registered method.
    #[arg(long)]
    pub all_methods: bool,
    /// Methods to run, comma-separated (sm1, sm2, ...).
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<String>,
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
    /// Vertices of a dense map evaluated: a count or `all`.
    #[arg(long, default_value = "512")]
    pub eval_samples: EvalSamples,
    /// Geodesic engine of the evaluation: fmm, heat or dijkstra.
    #[arg(long, default_value = "fmm")]
    pub geodesics: geodesics::Method,
    /// Skip the (method, pair) runs already recorded in the output directory.
    #[arg(long)]
    pub resume: bool,
    /// Seconds a method may take on one pair before it is recorded as timed out.
    #[arg(long)]
    pub pair_timeout: Option<f64>,
    /// No progress bar and no tables on the terminal; only the summary line.
    #[arg(long)]
    pub quiet: bool,
    /// Exit with code 1 if any run failed or timed out.
    #[arg(long)]
    pub strict: bool,
}

/// What a sweep set out to do, stored in `OUT/sweep.json` so that `runner
/// tables` can rebuild the tables from the records alone.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The dataset directory.
    pub data: String,
    /// Methods, in table order.
    pub methods: Vec<String>,
    /// Pairs, `NNNN.class.k`.
    pub pairs: Vec<String>,
}

fn record_path(out: &Path, method: &str, pair: &str) -> PathBuf {
    out.join("records")
        .join(method)
        .join(format!("{pair}.json"))
}

fn read_record(path: &Path) -> Option<Record> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

fn write_json(path: &Path, v: &impl Serialize) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
    }
    let text = serde_json::to_string_pretty(v)?;
    mesh_core::io::write_atomically(path, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())?;
        w.write_all(b"\n")
    })?;
    Ok(())
}

/// Peak resident memory of this process, from /proc (Linux), in MB.
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Name of the threads methods run in; their panics are recorded, not printed.
const METHOD_THREAD: &str = "method";

/// Keep the default panic report for every thread but the methods' own.
fn quiet_method_panics() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().name() != Some(METHOD_THREAD) {
            default(info);
        }
    }));
}

/// Run `m` on one pair in a thread of its own, so that a panic is caught and
/// a time-out can be given up on (the thread is then left to finish alone).
fn run_method(
    m: Arc<dyn Matcher>,
    null: Arc<Shape>,
    target: Arc<Shape>,
    timeout: Option<Duration>,
) -> (std::result::Result<Correspondence, (Status, String)>, f64) {
    let (tx, rx) = std::sync::mpsc::channel();
    let start = Instant::now();
    let spawned = std::thread::Builder::new()
        .name(METHOD_THREAD.into())
        .spawn(move || {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                m.correspond(&null, &target)
            }));
            let _ = tx.send(r);
        });
    if let Err(e) = spawned {
        return (
            Err((Status::Failed, format!("could not start a thread: {e}"))),
            0.0,
        );
    }
    let got = match timeout {
        Some(t) => rx
            .recv_timeout(t)
            .map_err(|e| matches!(e, std::sync::mpsc::RecvTimeoutError::Timeout)),
        None => rx.recv().map_err(|_| false),
    };
    let secs = start.elapsed().as_secs_f64();
    let r = match got {
        Ok(Ok(Ok(c))) => Ok(c),
        Ok(Ok(Err(e))) => Err((Status::Failed, e.to_string())),
        Ok(Err(panic)) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err((Status::Failed, format!("panicked: {msg}")))
        }
        Err(true) => Err((
            Status::Timeout,
            format!(
                "no answer within {:.1} s",
                timeout.map_or(0.0, |t| t.as_secs_f64())
            ),
        )),
        Err(false) => Err((
            Status::Failed,
            "the method's thread ended without an answer".into(),
        )),
    };
    (r, secs)
}

/// The whole sweep; returns the process's exit code.
pub fn run(a: &SweepArgs) -> Result<u8> {
    let start = Instant::now();
    quiet_method_panics();
    if let Some(j) = a.jobs {
        rayon::ThreadPoolBuilder::new()
            .num_threads(j.max(1))
            .build_global()
            .context("--jobs")?;
    }
    let names: Vec<String> = if a.all_methods {
        methods::NAMES.iter().map(|s| s.to_string()).collect()
    } else {
        a.methods.clone()
    };
    if names.is_empty() {
        bail!(
            "no method to run: give --all-methods or --methods (one of {})",
            methods::NAMES.join(", ")
        );
    }
    let matchers: Vec<Arc<dyn Matcher>> = names
        .iter()
        .map(|n| methods::matcher(n).map(Arc::from))
        .collect::<Result<_>>()?;
    let data_dir = match &a.data {
        Some(d) => d.clone(),
        None => {
            let (dir, made) = ensure_default(a.cache.as_deref(), DEFAULT_VERTICES, a.seed)?;
            if !a.quiet {
                eprintln!(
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
        eprintln!(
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
    std::fs::create_dir_all(&a.out).with_context(|| a.out.display().to_string())?;
    write_json(&a.out.join("sweep.json"), &plan)?;
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new((selected.len() * names.len()) as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} runs  {msg}  [{elapsed} elapsed, {eta} left]",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let timeout = a.pair_timeout.map(Duration::from_secs_f64);
    let mut shapes: Vec<u16> = selected.iter().map(|k| k.shape).collect();
    shapes.dedup();
    for shape in shapes {
        let pairs: Vec<PairKey> = selected
            .iter()
            .copied()
            .filter(|k| k.shape == shape)
            .collect();
        // What is left to do on this null.
        let todo: Vec<(PairKey, Vec<usize>)> = pairs
            .iter()
            .map(|k| {
                let left: Vec<usize> = (0..names.len())
                    .filter(|&i| {
                        !(a.resume
                            && read_record(&record_path(&a.out, &names[i], &k.stem())).is_some())
                    })
                    .collect();
                (*k, left)
            })
            .collect();
        let done = todo
            .iter()
            .map(|(_, l)| names.len() - l.len())
            .sum::<usize>();
        bar.inc(done as u64);
        if todo.iter().all(|(_, l)| l.is_empty()) {
            continue;
        }
        bar.set_message(format!("shape {shape:04}: preparing"));
        // The null, its preparation and its evaluator; if any of it fails,
        // every run of this null is recorded as failed and the sweep goes on.
        let setup = || -> Result<(Arc<Shape>, Evaluator)> {
            let null_mesh = data.null_mesh(shape)?;
            let sym = data.symmetry(shape)?;
            let null = Arc::new(Shape::new(format!("{shape:04}.null.0"), null_mesh.clone()));
            // A failed or panicking preparation fails again on each pair,
            // where it is recorded; it does not stop the sweep.
            for m in &matchers {
                let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| m.prepare(&null)));
            }
            let fields =
                FieldCache::new(&null_mesh, a.geodesics, benchmark::fields::DEFAULT_BUDGET)?;
            Ok((null, Evaluator::new(null_mesh, sym, fields)?))
        };
        let (null, evaluator) = match setup() {
            Ok(v) => v,
            Err(e) => {
                let msg = format!("null shape {shape:04}: {e:#}");
                for (key, left) in &todo {
                    for &i in left {
                        let rec = Record {
                            method: names[i].clone(),
                            pair: key.stem(),
                            status: Status::Failed,
                            message: Some(msg.clone()),
                            score: None,
                            seconds: 0.0,
                            diagnostics: vec![],
                        };
                        write_json(&record_path(&a.out, &names[i], &key.stem()), &rec)?;
                        bar.inc(1);
                    }
                }
                continue;
            }
        };
        // Up to `--pairs-at-once` pairs at a time, each in a scoped thread of
        // its own (not a pool worker: a method runs in a thread of its own and
        // uses the rayon pool inside, which a pool worker waiting for it would
        // deadlock). The first error stops the others taking new pairs.
        let ctx = PairContext {
            a,
            names: &names,
            matchers: &matchers,
            data: &data,
            null: &null,
            evaluator: &evaluator,
            timeout,
            bar: &bar,
        };
        let work: Vec<&(PairKey, Vec<usize>)> =
            todo.iter().filter(|(_, left)| !left.is_empty()).collect();
        let next = AtomicUsize::new(0);
        let stop = AtomicBool::new(false);
        let workers = a.pairs_at_once.clamp(1, work.len().max(1));
        let results: Vec<Result<()>> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..workers)
                .map(|_| {
                    scope.spawn(|| -> Result<()> {
                        while !stop.load(Ordering::Relaxed) {
                            let Some((key, left)) = work.get(next.fetch_add(1, Ordering::Relaxed))
                            else {
                                break;
                            };
                            if let Err(e) = run_pair(&ctx, key, left) {
                                stop.store(true, Ordering::Relaxed);
                                return Err(e);
                            }
                        }
                        Ok(())
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err(anyhow::anyhow!("a sweep worker panicked")))
                })
                .collect()
        });
        results.into_iter().collect::<Result<()>>()?;
    }
    bar.finish_and_clear();
    let (tables, counts) = write_tables(&a.out, &plan)?;
    if !a.quiet {
        println!("{}", tables.to_markdown());
    }
    let (ok, failed, timed_out) = counts;
    println!(
        "{} pairs x {} methods: {ok} scored, {failed} failed, {timed_out} timed out in {:.1} s; tables in {} (peak memory {})",
        plan.pairs.len(),
        plan.methods.len(),
        start.elapsed().as_secs_f64(),
        a.out.join("tables.md").display(),
        peak_memory_mb().map_or("unknown".into(), |m| format!("{m:.0} MB")),
    );
    Ok(if a.strict && failed + timed_out > 0 {
        1
    } else {
        0
    })
}

/// What every pair of one null shares.
struct PairContext<'a> {
    a: &'a SweepArgs,
    names: &'a [String],
    matchers: &'a [Arc<dyn Matcher>],
    data: &'a Dataset,
    null: &'a Arc<Shape>,
    evaluator: &'a Evaluator,
    timeout: Option<Duration>,
    bar: &'a ProgressBar,
}

/// Run the methods `left` (indices into `names`) on the pair `key`, score
/// them together and write their records.
fn run_pair(ctx: &PairContext<'_>, key: &PairKey, left: &[usize]) -> Result<()> {
    let PairContext {
        a,
        names,
        matchers,
        data,
        null,
        evaluator,
        timeout,
        bar,
    } = *ctx;
    let stem = key.stem();
    let record =
        |i: usize, status: Status, message: Option<String>, score, secs, diagnostics| Record {
            method: names[i].clone(),
            pair: stem.clone(),
            status,
            message,
            score,
            seconds: secs,
            diagnostics,
        };
    let pair = match data.load(key) {
        Ok(p) => p,
        Err(e) => {
            for &i in left {
                write_json(
                    &record_path(&a.out, &names[i], &stem),
                    &record(i, Status::Failed, Some(e.to_string()), None, 0.0, vec![]),
                )?;
                bar.inc(1);
            }
            return Ok(());
        }
    };
    let target = Arc::new(Shape::new(stem.clone(), pair.mesh.clone()));
    let mut outcomes = Vec::new();
    for &i in left {
        bar.set_message(format!("{stem} {}", names[i]));
        let (r, secs) = run_method(matchers[i].clone(), null.clone(), target.clone(), timeout);
        outcomes.push((i, r, secs));
    }
    // Score the successful ones together (shared fields).
    let ok: Vec<&Correspondence> = outcomes
        .iter()
        .filter_map(|(_, r, _)| r.as_ref().ok())
        .collect();
    // An evaluation that cannot run at all fails each method's run.
    let (mut scores, eval_error) = match Evaluator::sample(&pair.mesh, a.eval_samples)
        .and_then(|sample| evaluator.score_all(&pair.mesh, &pair.labels, &ok, &sample))
    {
        Ok(v) => (v.into_iter(), None),
        Err(e) => (Vec::new().into_iter(), Some(e.to_string())),
    };
    for (i, r, secs) in outcomes {
        let rec = match r {
            Ok(c) => match scores.next() {
                Some(Ok(s)) => record(i, Status::Ok, None, Some(s), secs, c.diagnostics.clone()),
                Some(Err(e)) => record(
                    i,
                    Status::Failed,
                    Some(format!("evaluation: {e}")),
                    None,
                    secs,
                    c.diagnostics.clone(),
                ),
                None => record(
                    i,
                    Status::Failed,
                    Some(format!(
                        "evaluation: {}",
                        eval_error.as_deref().unwrap_or("not evaluated")
                    )),
                    None,
                    secs,
                    vec![],
                ),
            },
            Err((status, msg)) => record(i, status, Some(msg), None, secs, vec![]),
        };
        write_json(&record_path(&a.out, &names[i], &stem), &rec)?;
        bar.inc(1);
    }
    Ok(())
}

/// Rebuild the tables of `plan` from the records in `out`, write them in
/// every format, and count the records by status.
pub fn write_tables(out: &Path, plan: &Plan) -> Result<(Tables, (usize, usize, usize))> {
    let mut records = Vec::new();
    let mut counts = (0, 0, 0);
    for m in &plan.methods {
        for p in &plan.pairs {
            if let Some(r) = read_record(&record_path(out, m, p)) {
                match r.status {
                    Status::Ok => counts.0 += 1,
                    Status::Failed => counts.1 += 1,
                    Status::Timeout => counts.2 += 1,
                }
                records.push(r);
            }
        }
    }
    let expected: Vec<PairKey> = records_keys(&plan.pairs);
    let tables = Tables::new(&records, &plan.methods, &expected);
    let put = |name: &str, text: String| -> Result<()> {
        mesh_core::io::write_atomically(&out.join(name), |w| {
            use std::io::Write;
            w.write_all(text.as_bytes())
        })?;
        Ok(())
    };
    put("tables.md", tables.to_markdown())?;
    put("tables.csv", tables.to_csv())?;
    put("tables.tex", tables.to_latex())?;
    put("tables.json", serde_json::to_string_pretty(&tables)? + "\n")?;
    Ok((tables, counts))
}

fn records_keys(pairs: &[String]) -> Vec<PairKey> {
    pairs.iter().filter_map(|p| p.parse().ok()).collect()
}

/// `runner tables --results DIR`.
pub fn tables(results: &Path) -> Result<()> {
    let plan_file = results.join("sweep.json");
    let text =
        std::fs::read_to_string(&plan_file).with_context(|| plan_file.display().to_string())?;
    let plan: Plan =
        serde_json::from_str(&text).with_context(|| plan_file.display().to_string())?;
    let (tables, (ok, failed, timed_out)) = write_tables(results, &plan)?;
    println!("{}", tables.to_markdown());
    println!(
        "{ok} scored, {failed} failed, {timed_out} timed out; tables in {}",
        results.join("tables.md").display()
    );
    Ok(())
}
