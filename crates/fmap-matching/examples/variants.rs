//! fm with a few parameters changed, scored with the paper's measure on
//! chosen pairs of any dataset in the SHREC'10 layout (S = 512 evaluation
//! samples, fast marching, through the sweep executor): the tool behind the variant tables
//! of `docs/results.md`.
//!
//!     cargo run --release -p fmap-matching --example variants -- DATA PAIR[,PAIR...] [name=value ...]
//!
//! with names `hypotheses`, `beam`, `select_size`, `k_max`, `search_radius`,
//! `dense_rounds`, `w_comm`, `w_orient`, `w_prior`, `subsample`, `free_start`
//! (0 or 1), `free_orient`, `spike_ratio` (`inf` turns it off), `untwist`
//! (0 or 1).

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use benchmark::sweep::{Method, Settings, Silent, Sweep};
use dataset::{Dataset, PairKey};
use fmap_matching::{FmMatcher, FmParams};
use std::sync::Arc;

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
            "free_orient" => p.free_orient = f,
            "spike_ratio" => p.spike_ratio = f,
            "untwist" => p.untwist = f != 0.0,
            other => panic!("unknown parameter {other}"),
        }
    }
    let fm = FmMatcher::new(p).unwrap();
    let methods = [Method::new(Arc::new(fm))];
    let settings = Settings {
        field_budget: 1 << 28,
        pairs_at_once: 1,
        ..Settings::default()
    };
    let mut records = Sweep::new(&d, &methods, pairs.clone())
        .settings(settings)
        .run(&Silent)
        .unwrap();
    records.sort_by_key(|r| pairs.iter().position(|p| p.stem() == r.pair));
    let mut total = 0.0;
    for r in &records {
        let s = r.score.as_ref().unwrap_or_else(|| {
            panic!("{}: {}", r.pair, r.message.as_deref().unwrap_or("no score"))
        });
        println!("{} {:.2} ({:.1} s)", r.pair, s.d, r.seconds);
        total += s.d;
    }
    println!(
        "average {:.2} over {} pairs",
        total / pairs.len() as f64,
        pairs.len()
    );
}
