//! fm with a few parameters changed, scored with the paper's measure on
//! chosen pairs of any dataset in the SHREC'10 layout (S = 512 evaluation
//! samples, fast marching, as a sweep): the tool behind the variant tables
//! of `docs/results.md`.
//!
//!     cargo run --release -p fmap-matching --example variants -- DATA PAIR[,PAIR...] [name=value ...]
//!
//! with names `hypotheses`, `beam`, `select_size`, `k_max`, `search_radius`,
//! `dense_rounds`, `w_comm`, `w_orient`, `w_prior`, `subsample`, `free_start`
//! (0 or 1), `spike_ratio` (`inf` turns it off).

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use benchmark::{EvalSamples, Evaluator, FieldCache};
use dataset::{Dataset, PairKey};
use fmap_matching::{FmMatcher, FmParams};
use mesh_core::{Matcher, Shape};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    assert!(
        args.len() >= 2,
        "usage: variants DATA PAIR[,PAIR...] [name=value ...]"
    );
    let d = Dataset::open(std::path::Path::new(&args[0])).unwrap();
    let pairs: Vec<PairKey> = args[1].split(',').map(|s| s.parse().unwrap()).collect();
    let mut p = FmParams::default();
    for kv in &args[2..] {
        let (name, value) = kv.split_once('=').unwrap();
        let f: f64 = value.parse().unwrap();
        match name {
            "hypotheses" => p.hypotheses = f as usize,
            "beam" => p.beam = f as usize,
            "select_size" => p.select_size = f as usize,
            "k_max" => p.k_max = f as usize,
            "search_radius" => p.search_radius = f,
            "dense_rounds" => p.dense_rounds = f as usize,
            "w_comm" => p.w_comm = f,
            "w_orient" => p.w_orient = f,
            "w_prior" => p.w_prior = f,
            "subsample" => p.subsample = f as usize,
            "free_start" => p.free_start = f != 0.0,
            "spike_ratio" => p.spike_ratio = f,
            other => panic!("unknown parameter {other}"),
        }
    }
    let fm = FmMatcher::new(p).unwrap();
    let mut total = 0.0;
    for pair in &pairs {
        let x = d.null_mesh(pair.shape).unwrap();
        let sym = d.symmetry(pair.shape).unwrap();
        let fields = FieldCache::new(&x, geodesics::Method::Fmm, 1 << 28).unwrap();
        let e = Evaluator::new(x.clone(), sym, fields).unwrap();
        let loaded = d.load(pair).unwrap();
        let (null, target) = (
            Shape::new("null", x),
            Shape::new(pair.stem(), loaded.mesh.clone()),
        );
        let t = std::time::Instant::now();
        let c = fm.correspond(&null, &target).unwrap();
        let seconds = t.elapsed().as_secs_f64();
        let sample = Evaluator::sample(&loaded.mesh, EvalSamples::Count(512)).unwrap();
        let s = e.score(&loaded.mesh, &loaded.labels, &c, &sample).unwrap();
        println!("{} {:.2} ({:.1} s)", pair.stem(), s.d, seconds);
        total += s.d;
    }
    println!(
        "average {:.2} over {} pairs",
        total / pairs.len() as f64,
        pairs.len()
    );
}
