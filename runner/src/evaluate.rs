//! `runner evaluate`: score one correspondence file against a dataset's ground
//! truth.

use anyhow::{Context, Result, anyhow};
use benchmark::tables::{Record, Status};
use benchmark::{EvalSamples, Evaluator, FieldCache, mapfile};
use dataset::{Dataset, PairKey};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `runner evaluate`.
#[derive(clap::Args)]
pub struct EvaluateArgs {
    /// The dataset directory (SHREC'10 layout).
    #[arg(long)]
    data: PathBuf,
    /// The pair, `NNNN.class.k`.
    #[arg(long)]
    pair: String,
    /// The correspondence: one point of the null per vertex of the transformed
    /// shape (the `.labels` format), or lines `y x` for a sparse map; see
    /// docs/protocol.md.
    #[arg(long)]
    map: PathBuf,
    /// Vertices of a dense map evaluated: `all` (every vertex, exactly;
    /// past the work budget a random sample with its standard error) or a
    /// count (a farthest-point sample).
    #[arg(long, default_value = "all")]
    eval_samples: EvalSamples,
    /// Geodesic engine of the evaluation: fmm, heat or dijkstra.
    #[arg(long, default_value = "fmm")]
    geodesics: geodesics::Method,
    /// Format of the map (default: its header, else by points per line):
    /// dense, dense0, sparse or surface.
    #[arg(long)]
    map_format: Option<mapfile::MapFormat>,
    /// The method name to put in the record.
    #[arg(long, default_value = "file")]
    method: String,
}

/// Parse `NNNN.class.k`.
pub fn parse_pair(s: &str) -> Result<PairKey> {
    s.parse().map_err(|e: String| anyhow!("--pair `{s}`: {e}"))
}

pub fn run(a: &EvaluateArgs) -> Result<serde_json::Value> {
    let key = parse_pair(&a.pair)?;
    let data = Dataset::open(&a.data)?;
    let pair = data.load(&key)?;
    let null = data.null_mesh(key.shape)?;
    let sym = data.symmetry(key.shape)?;
    let map = mapfile::read_map_file(&a.map, a.map_format)?;
    map.check(&pair.mesh, &null)?;
    let c = map.correspondence;
    let start = Instant::now();
    let fields = FieldCache::new(&null, a.geodesics, benchmark::fields::DEFAULT_BUDGET)?;
    let e = Evaluator::new(null, sym, fields)?;
    let score = e
        .score_pair(&pair.mesh, &pair.labels, &[&c], a.eval_samples)
        .and_then(|mut s| {
            s.pop().unwrap_or(Err(benchmark::BenchError::Empty {
                what: "no correspondence",
            }))
        })
        .with_context(|| a.map.display().to_string())?;
    let record = Record {
        method: a.method.clone(),
        pair: key.stem(),
        status: Status::Ok,
        message: None,
        score: Some(score),
        seconds: 0.0,
        diagnostics: vec![("evaluation_seconds".into(), start.elapsed().as_secs_f64())],
        provenance: None,
    };
    Ok(serde_json::to_value(&record)?)
}
