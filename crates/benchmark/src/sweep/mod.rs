//! The sweep executor: every selected pair of a dataset times every method,
//! scored with the paper's measure, one [`Record`] per (method, pair) handed
//! to a [`RecordStore`] (if any) and an [`Observer`] as soon as it is done.
//! The runner's sweep, `runner score`, the real-data tests and the fm
//! variants tool all go through [`Sweep::run`].
//!
//! Work is scheduled by null shape: each null is loaded, prepared by every
//! method (eigenvectors, factorizations) and given one field cache, its pairs
//! run [`Settings::pairs_at_once`] at a time (each method parallel inside),
//! and it is dropped before the next null, so memory holds one null's
//! precomputation at a time. A method that fails, panics or overruns its
//! time-out on a pair is recorded with its message and the sweep goes on;
//! with [`Settings::resume`] the runs already in the store are skipped, so an
//! interrupted sweep loses nothing written and ends with the same tables.

mod isolate;
mod lock;
mod provenance;
mod shard;
mod store;

pub use isolate::{
    MAX_PAIR_SECONDS, METHOD_THREAD, Outcome, STOP_GRACE, Unmatched, pair_seconds,
    quiet_method_panics, run_isolated,
};
pub use lock::SweepLock;
pub use provenance::{Provenance, program};
pub use shard::Shard;
pub use store::{Counts, Merged, Plan, RecordStore};

use crate::error::{BenchError, Result};
use crate::fields::{DEFAULT_BUDGET, FieldCache};
use crate::measure::{EvalSamples, Evaluator};
use crate::tables::{Record, Status};
use dataset::{Dataset, PairKey};
use mesh_core::{Correspondence, Matcher, Shape};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A method as a sweep knows it: the name its records and tables carry
/// (a variant's own, which may differ from the matcher's), the matcher, and
/// the time it may take on one pair.
#[derive(Clone)]
pub struct Method {
    /// Name in records and tables.
    pub name: String,
    /// The matcher.
    pub matcher: Arc<dyn Matcher>,
    /// Time-out of one pair (`None`: no limit).
    pub timeout: Option<Duration>,
    /// What besides the program decides its results (the built-in method
    /// and the parameters given, an external program's command), as
    /// records carry it: `--resume` reuses only records made with the same.
    pub params: String,
}

impl Method {
    /// `matcher` under its own name, without a time-out.
    pub fn new(matcher: Arc<dyn Matcher>) -> Self {
        Self {
            name: matcher.name().to_string(),
            params: matcher.name().to_string(),
            matcher,
            timeout: None,
        }
    }
}

impl std::fmt::Debug for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Method")
            .field("name", &self.name)
            .field("timeout", &self.timeout)
            .field("params", &self.params)
            .finish()
    }
}

/// How a sweep runs and scores.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Vertices of `Y` a dense map is scored on (default all, exactly).
    pub eval_samples: EvalSamples,
    /// Geodesic engine of the measure (default fast marching).
    pub geodesics: geodesics::Method,
    /// Memory budget of one null's field cache, in bytes.
    pub field_budget: usize,
    /// Pairs of a null run at once, each in a thread of its own (default 2;
    /// one pair at a time leaves a third of two cores idle).
    pub pairs_at_once: usize,
    /// Skip the runs already recorded in the store (made under the same
    /// settings; other records stop the sweep before it starts, see
    /// `force`).
    pub resume: bool,
    /// With `resume`, run again the recorded runs made under other
    /// settings (another dataset, measure, method parameters or program)
    /// instead of refusing to mix them.
    pub force: bool,
    /// Keep each scored run's map and per-point errors in the store (what
    /// the report draws).
    pub keep_maps: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            eval_samples: EvalSamples::default(),
            geodesics: geodesics::Method::Fmm,
            field_budget: DEFAULT_BUDGET,
            pairs_at_once: 2,
            resume: false,
            force: false,
            keep_maps: true,
        }
    }
}

/// What a sweep tells as it goes (a progress bar, a log); every method has a
/// default that does nothing. Called from the sweep's worker threads.
pub trait Observer: Sync {
    /// The number of runs the sweep covers, before it starts.
    fn planned(&self, runs: usize) {
        let _ = runs;
    }
    /// Runs skipped because they are recorded already.
    fn skipped(&self, runs: usize) {
        let _ = runs;
    }
    /// A null's preparation begins.
    fn preparing(&self, shape: u16) {
        let _ = shape;
    }
    /// A method starts on a pair.
    fn running(&self, method: &str, pair: &PairKey) {
        let _ = (method, pair);
    }
    /// With `resume`, `count` record files could not be read (`first` says
    /// why the first could not): their runs are made again.
    fn unreadable(&self, count: usize, first: &BenchError) {
        let _ = (count, first);
    }
    /// A run ended and was recorded.
    fn recorded(&self, record: &Record) {
        let _ = record;
    }
}

/// An observer that says nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Observer for Silent {}

/// One pair's runs still to make: the methods (indices) and the digest of
/// the pair's files that their records carry.
#[derive(Clone, Debug)]
struct PairRuns {
    key: PairKey,
    data: String,
    methods: Vec<usize>,
}

/// Which runs to leave out: `skip(method index, pair)`.
type SkipRule<'a> = Box<dyn Fn(usize, &PairKey) -> bool + Sync + 'a>;

/// One sweep over `pairs` x `methods` of a dataset.
pub struct Sweep<'a> {
    data: &'a Dataset,
    methods: &'a [Method],
    pairs: Vec<PairKey>,
    settings: Settings,
    store: Option<&'a RecordStore>,
    plan: Option<&'a Plan>,
    skip: Option<SkipRule<'a>>,
    interrupt: Option<Arc<AtomicBool>>,
}

impl<'a> Sweep<'a> {
    /// Every method on every pair (in the order given; pairs of one null
    /// together), scored with the default [`Settings`], kept in memory only.
    pub fn new(data: &'a Dataset, methods: &'a [Method], pairs: Vec<PairKey>) -> Self {
        Self {
            data,
            methods,
            pairs,
            settings: Settings::default(),
            store: None,
            plan: None,
            skip: None,
            interrupt: None,
        }
    }

    /// Stop when `flag` is set (by a signal handler): the running methods
    /// are stopped through their [`mesh_core::Cancel`], no run starts, and
    /// the runs it stopped are not recorded, so a resume makes them again.
    pub fn interrupt(mut self, flag: Arc<AtomicBool>) -> Self {
        self.interrupt = Some(flag);
        self
    }

    /// Whether the sweep was interrupted.
    fn interrupted(&self) -> bool {
        self.interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// Run with `settings`.
    pub fn settings(mut self, settings: Settings) -> Self {
        self.settings = settings;
        self
    }

    /// Write each record into `store` (and, with `resume`, skip what it holds).
    pub fn store(mut self, store: &'a RecordStore) -> Self {
        self.store = Some(store);
        self
    }

    /// Write `plan` into the store (`sweep.json`) once the runs are known to
    /// start: a resume refused for mixed settings leaves the old plan.
    pub fn plan(mut self, plan: &'a Plan) -> Self {
        self.plan = Some(plan);
        self
    }

    /// Leave out the runs `(method index, pair)` for which `skip` is true.
    pub fn skip(mut self, skip: impl Fn(usize, &PairKey) -> bool + Sync + 'a) -> Self {
        self.skip = Some(Box::new(skip));
        self
    }

    /// The settings a run of `key` by method `i` is made under, `data`
    /// the digest of the pair's files.
    fn provenance(&self, i: usize, data: &str) -> Provenance {
        Provenance {
            data: data.to_string(),
            measure: format!(
                "eval_samples {}, geodesics {}",
                match self.settings.eval_samples {
                    EvalSamples::All => "all".to_string(),
                    EvalSamples::Count(n) => n.to_string(),
                },
                self.settings.geodesics.name()
            ),
            method: self.methods[i].params.clone(),
            program: program(),
        }
    }

    /// Each pair with the methods still to run on it and the digest of its
    /// files (read only for pairs with a run to make or check). With
    /// `resume`, a run recorded under the same settings is left out; one
    /// recorded under others is an error (the first is named), or with
    /// `force` is run again.
    fn runs_left(&self) -> Result<(Vec<PairRuns>, Vec<BenchError>)> {
        let mut left = Vec::with_capacity(self.pairs.len());
        let mut unreadable = Vec::new();
        let mut mismatched: Vec<(usize, PairKey, String)> = Vec::new();
        let mut file_digests: HashMap<std::path::PathBuf, u64> = HashMap::new();
        let mut of_file = |path: &std::path::Path| {
            *file_digests
                .entry(path.to_path_buf())
                .or_insert_with(|| provenance::file_digest(path))
        };
        for key in &self.pairs {
            let wanted: Vec<usize> = (0..self.methods.len())
                .filter(|&i| !self.skip.as_ref().is_some_and(|s| s(i, key)))
                .collect();
            if wanted.is_empty() {
                left.push(PairRuns {
                    key: *key,
                    data: String::new(),
                    methods: wanted,
                });
                continue;
            }
            let data = provenance::digest_with(self.data.pair_files(key), &mut of_file);
            let mut methods = Vec::new();
            for i in wanted {
                let recorded = match self.store {
                    Some(store) if self.settings.resume => {
                        match store.read_checked(&self.methods[i].name, &key.stem()) {
                            Ok(r) => r,
                            Err(e) => {
                                unreadable.push(e);
                                None
                            }
                        }
                    }
                    _ => None,
                };
                let Some(record) = recorded else {
                    methods.push(i);
                    continue;
                };
                let now = self.provenance(i, &data);
                let difference = match &record.provenance {
                    Some(then) => then.difference(&now),
                    None => Some("no settings recorded (an older sweep)".to_string()),
                };
                if let Some(difference) = difference {
                    mismatched.push((i, *key, difference));
                    methods.push(i);
                }
            }
            left.push(PairRuns {
                key: *key,
                data,
                methods,
            });
        }
        if let (Some((i, key, difference)), false) = (mismatched.first(), self.settings.force) {
            return Err(BenchError::ResumeMismatch {
                dir: self
                    .store
                    .map(|s| s.dir().to_path_buf())
                    .unwrap_or_default(),
                runs: mismatched.len(),
                method: self.methods[*i].name.clone(),
                pair: key.stem(),
                difference: difference.clone(),
            });
        }
        Ok((left, unreadable))
    }

    /// Run the sweep; returns the records of the runs it made (not those it
    /// skipped), in no particular order. Errors are the store's only: a
    /// method's or a null's failure is a record.
    pub fn run(&self, observer: &dyn Observer) -> Result<Vec<Record>> {
        quiet_method_panics();
        let made = Mutex::new(Vec::new());
        let emit = |record: Record| -> Result<()> {
            if let Some(store) = self.store {
                store.write(&record)?;
            }
            observer.recorded(&record);
            made.lock().unwrap_or_else(|p| p.into_inner()).push(record);
            Ok(())
        };
        let (left, unreadable) = self.runs_left()?;
        if let Some(first) = unreadable.first() {
            observer.unreadable(unreadable.len(), first);
        }
        if let (Some(store), Some(plan)) = (self.store, self.plan) {
            store.write_plan(plan)?;
        }
        let runs = self.pairs.len() * self.methods.len();
        observer.planned(runs);
        let mut shapes: Vec<u16> = self.pairs.iter().map(|k| k.shape).collect();
        shapes.dedup();
        for shape in shapes {
            if self.interrupted() {
                break;
            }
            let todo: Vec<&PairRuns> = left.iter().filter(|r| r.key.shape == shape).collect();
            let skipped = todo
                .iter()
                .map(|r| self.methods.len() - r.methods.len())
                .sum();
            observer.skipped(skipped);
            if todo.iter().all(|r| r.methods.is_empty()) {
                continue;
            }
            observer.preparing(shape);
            // Only the methods with runs left on this null prepare it (a
            // shard's share of the methods, a resumed sweep's rest).
            let mut needed: Vec<usize> = todo
                .iter()
                .flat_map(|r| r.methods.iter().copied())
                .collect();
            needed.sort_unstable();
            needed.dedup();
            let (null, evaluator) = match self.prepare_null(shape, &needed) {
                Ok(v) => v,
                Err(e) => {
                    // Every run of this null fails with the reason; the sweep
                    // goes on.
                    let msg = format!("null shape {shape:04}: {e}");
                    for runs in &todo {
                        for &i in &runs.methods {
                            emit(self.record(i, runs, Status::Failed, Some(msg.clone())))?;
                        }
                    }
                    continue;
                }
            };
            let work: Vec<&PairRuns> = todo.into_iter().filter(|r| !r.methods.is_empty()).collect();
            self.run_pairs(&work, &null, &evaluator, observer, &emit)?;
        }
        Ok(made.into_inner().unwrap_or_else(|p| p.into_inner()))
    }

    /// The null, prepared by the methods `needed`, and its evaluator.
    fn prepare_null(&self, shape: u16, needed: &[usize]) -> Result<(Arc<Shape>, Evaluator)> {
        let null_mesh = self.data.null_mesh(shape)?;
        let sym = self.data.symmetry(shape)?;
        let origin = self
            .data
            .nulls()
            .get(&shape)
            .map(|e| format!("X = {}", e.mesh.display()));
        let mut null = Shape::new(format!("{shape:04}.null.0"), null_mesh.clone());
        if let Some(origin) = origin {
            null = null.with_origin(origin);
        }
        let null = Arc::new(null);
        // A failed or panicking preparation fails again on each pair, where
        // it is recorded; it does not stop the sweep.
        for m in needed.iter().map(|&i| &self.methods[i]) {
            let _ =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| m.matcher.prepare(&null)));
        }
        let fields = FieldCache::new(
            &null_mesh,
            self.settings.geodesics,
            self.settings.field_budget,
        )?;
        Ok((null, Evaluator::new(null_mesh, sym, fields)?))
    }

    /// Up to `pairs_at_once` pairs at a time, each in a scoped thread of its
    /// own (not a pool worker: a method runs in a thread of its own and uses
    /// the rayon pool inside, which a pool worker waiting for it would
    /// deadlock). The first error stops the others taking new pairs.
    fn run_pairs(
        &self,
        work: &[&PairRuns],
        null: &Arc<Shape>,
        evaluator: &Evaluator,
        observer: &dyn Observer,
        emit: &(dyn Fn(Record) -> Result<()> + Sync),
    ) -> Result<()> {
        let next = AtomicUsize::new(0);
        let stop = AtomicBool::new(false);
        let workers = self.settings.pairs_at_once.clamp(1, work.len().max(1));
        let results: Vec<Result<()>> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..workers)
                .map(|_| {
                    scope.spawn(|| -> Result<()> {
                        while !stop.load(Ordering::Relaxed) && !self.interrupted() {
                            let Some(runs) = work.get(next.fetch_add(1, Ordering::Relaxed)) else {
                                break;
                            };
                            if let Err(e) = self.run_pair(runs, null, evaluator, observer, emit) {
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
                        .unwrap_or_else(|_| Err(BenchError::Panicked { during: "a sweep" }))
                })
                .collect()
        });
        results.into_iter().collect()
    }

    /// A record of method `i` on the pair of `runs` without a score, with
    /// the settings it is made under.
    fn record(&self, i: usize, runs: &PairRuns, status: Status, message: Option<String>) -> Record {
        Record {
            method: self.methods[i].name.clone(),
            pair: runs.key.stem(),
            status,
            message: message.map(|m| mesh_core::io::message(&m)),
            score: None,
            seconds: 0.0,
            diagnostics: vec![],
            provenance: Some(self.provenance(i, &runs.data)),
        }
    }

    /// Run the methods of `runs` on its pair, score them together (shared
    /// fields) and emit their records.
    fn run_pair(
        &self,
        runs: &PairRuns,
        null: &Arc<Shape>,
        evaluator: &Evaluator,
        observer: &dyn Observer,
        emit: &(dyn Fn(Record) -> Result<()> + Sync),
    ) -> Result<()> {
        let key = &runs.key;
        let pair = match self.data.load(key) {
            Ok(p) => p,
            Err(e) => {
                for &i in &runs.methods {
                    emit(self.record(i, runs, Status::Failed, Some(e.to_string())))?;
                }
                return Ok(());
            }
        };
        let origin = self
            .data
            .pairs()
            .iter()
            .find(|p| p.key == *key)
            .map_or_else(|| key.stem(), |p| p.mesh.display().to_string());
        let target = Arc::new(
            Shape::new(key.stem(), pair.mesh.clone()).with_origin(format!("Y = {origin}")),
        );
        let mut outcomes = Vec::new();
        for &i in &runs.methods {
            if self.interrupted() {
                break;
            }
            let m = &self.methods[i];
            observer.running(&m.name, key);
            let (r, secs) = run_isolated(
                m.matcher.clone(),
                null.clone(),
                target.clone(),
                m.timeout,
                self.interrupt.clone(),
            );
            if matches!(r, Err(Unmatched::Interrupted)) {
                break;
            }
            outcomes.push((i, r, secs));
        }
        let ok: Vec<&Correspondence> = outcomes
            .iter()
            .filter_map(|(_, r, _)| r.as_ref().ok())
            .collect();
        // An evaluation that cannot run at all fails each method's run.
        let (mut scores, eval_error) = match evaluator.score_pair_with_errors(
            &pair.mesh,
            &pair.labels,
            &ok,
            self.settings.eval_samples,
        ) {
            Ok(v) => (v.into_iter(), None),
            Err(e) => (Vec::new().into_iter(), Some(e.to_string())),
        };
        for (i, r, secs) in outcomes {
            let mut rec = self.record(i, runs, Status::Failed, None);
            rec.seconds = secs;
            match r {
                Ok(c) => match scores.next() {
                    Some(Ok((s, errors))) => {
                        if let Some(store) = self.store.filter(|_| self.settings.keep_maps) {
                            store.write_map(&rec.method, &rec.pair, &c, &errors)?;
                        }
                        rec.status = Status::Ok;
                        rec.score = Some(s);
                        rec.diagnostics = c.diagnostics;
                    }
                    Some(Err(e)) => {
                        rec.message = Some(format!("evaluation: {e}"));
                        rec.diagnostics = c.diagnostics;
                    }
                    None => {
                        rec.message = Some(format!(
                            "evaluation: {}",
                            eval_error.as_deref().unwrap_or("not evaluated")
                        ));
                    }
                },
                Err(unmatched) => {
                    let Some((status, msg)) = unmatched.recorded() else {
                        continue;
                    };
                    rec.status = status;
                    rec.message = Some(msg);
                }
            }
            if let Some(m) = &rec.message {
                rec.message = Some(mesh_core::io::message(m));
            }
            emit(rec)?;
        }
        Ok(())
    }
}
