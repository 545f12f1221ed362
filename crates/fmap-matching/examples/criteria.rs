//! What fm's own criteria say of the ground truth on the real SHREC'10
//! isometry pairs: the embedding residual its dense rounds lower
//! (`sum_v m_v |phi_Y(v) - C phi_X(t(v))|^2` at the pair's full size, `C`
//! the map's pull-back) and the geodesic distortion it chooses between
//! paths by ([`fmap_matching::distortion`], on the first `PROBE` points of
//! Y's subsample), each for fm's map and for the true map, beside fm's D.
//! Where the true map scores worse than fm's on both, no refinement that
//! lowers either can bring fm's map to it.
//!
//! With `paths` after the directory, fm's steps started from the truth
//! instead: the true map settled by the dense rounds at the full size
//! (1, 6 and 20 rounds at most); the true `C` (its pull-back) at 20,
//! where fm's fitted start is, at 60 and at 120, grown on the subsamples
//! by ZoomOut steps of 4 (and of 1 from 20) up to where fm hands over to
//! the whole meshes, then fm's dense rounds; and the true map at the
//! hand-over size on the whole meshes, its dense rounds there and grown
//! on as fm grows them.
//!
//!     cargo run --release -p fmap-matching --example criteria -- ../shared/data/shrec10 [paths]

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use benchmark::EvalSamples;
use fmap_matching::{
    FmMatcher, FmParams, MapEstimate, distortion, refine::Refinement, rounds::Rounds, zoomout,
};
use mesh_core::{Correspondence, Density, MatchError, Matcher, Shape};
use std::collections::HashMap;
use std::sync::Arc;

/// Y's subsample points the distortion is read on.
const PROBE: usize = 256;

/// fm, its map returned with both criteria of its map and of the truth as
/// diagnostics.
struct Criteria {
    fm: FmMatcher,
    labels: HashMap<String, Vec<u32>>,
}

impl Matcher for Criteria {
    fn name(&self) -> &str {
        "fm-criteria"
    }

    fn density(&self) -> Density {
        Density::Dense
    }

    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        self.fm.prepare(shape)
    }

    fn correspond(&self, null: &Shape, target: &Shape) -> Result<Correspondence, MatchError> {
        let out = self.fm.correspond(null, target)?;
        let fm_map: Vec<u32> = out
            .pairs
            .iter()
            .map(|(_, x)| x.nearest_vertex(null.mesh()).0)
            .collect();
        let truth = &self.labels[target.name()];
        let (x, y) = (self.fm.prepared(null)?, self.fm.prepared(target)?);
        let rounds = Rounds::new(&x, &y);
        let residual = |t: &[u32]| rounds.residual(t, &rounds.pull_back(t, rounds.size()));
        let probe = &y.sample[..PROBE.min(y.sample.len())];
        let images = [&fm_map, truth].map(|t| probe.iter().map(|&v| t[v as usize]).collect());
        let distortions = distortion::of_maps(null, target, probe, &images)?;
        Ok(out
            .with_diagnostic("residual_fm", residual(&fm_map))
            .with_diagnostic("residual_truth", residual(truth))
            .with_diagnostic("distortion_fm", distortions[0])
            .with_diagnostic("distortion_truth", distortions[1]))
    }
}

/// fm's steps from the truth.
#[derive(Clone, Copy)]
enum FromTruth {
    /// The true map, then at most this many dense rounds at the full size.
    Settled(usize),
    /// The true `C` at this size on the subsamples, fm's ZoomOut (growing
    /// by `step`) and dense rounds on from it.
    Zoomed { size: usize, step: usize },
    /// The true `C` at the subsample's last size on the whole meshes, the
    /// dense rounds there and grown on as fm grows them.
    Grown,
}

struct Started {
    fm: FmMatcher,
    labels: HashMap<String, Vec<u32>>,
    start: FromTruth,
    name: String,
}

impl Matcher for Started {
    fn name(&self) -> &str {
        &self.name
    }

    fn density(&self) -> Density {
        Density::Dense
    }

    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        self.fm.prepare(shape)
    }

    fn correspond(&self, null: &Shape, target: &Shape) -> Result<Correspondence, MatchError> {
        let truth = self.labels[target.name()].clone();
        let p = self.fm.params();
        let (x, y) = (self.fm.prepared(null)?, self.fm.prepared(target)?);
        let rounds = Rounds::new(&x, &y);
        // Where the subsample's ZoomOut hands over to the whole meshes.
        let handover = match p.subsample_k_max {
            0 => rounds.size(),
            k => k.min(rounds.size()),
        };
        let map = match self.start {
            FromTruth::Settled(n) => rounds.settle(truth, n).0,
            FromTruth::Zoomed { size, step } => {
                let (px, py) = (x.phi_sample.as_ref(), y.phi_sample.as_ref());
                let it = zoomout::Iterate::start(px, py, &rounds.pull_back(&truth, size))
                    .grow(px, py, handover, step)?;
                let refinement = Refinement::new(null, target, &x, &y, p)?;
                let estimate = MapEstimate {
                    c: it.c,
                    map: it.map,
                };
                refinement.run(&estimate)?.map
            }
            FromTruth::Grown => {
                let c = rounds.pull_back(&truth, handover);
                let first = rounds.first_size(truth, c, p);
                rounds.grow_on(first, p).map
            }
        };
        Ok(Correspondence::dense(&map))
    }
}

/// The truth through fm's steps, one column per start.
fn paths(dir: &std::path::Path, labels: &HashMap<String, Vec<u32>>) {
    let fm = FmMatcher::new(FmParams::default()).unwrap();
    let starts = [
        ("settled 1", FromTruth::Settled(1)),
        ("settled 6", FromTruth::Settled(6)),
        ("settled 20", FromTruth::Settled(20)),
        (
            "true C at 20, by 4",
            FromTruth::Zoomed { size: 20, step: 4 },
        ),
        (
            "true C at 20, by 1",
            FromTruth::Zoomed { size: 20, step: 1 },
        ),
        (
            "true C at 60, by 4",
            FromTruth::Zoomed { size: 60, step: 4 },
        ),
        (
            "true C at 120, by 4",
            FromTruth::Zoomed { size: 120, step: 4 },
        ),
        ("true C at 120, grown", FromTruth::Grown),
    ];
    let methods: Vec<Arc<dyn Matcher>> = starts
        .iter()
        .map(|&(name, start)| {
            Arc::new(Started {
                fm: fm.clone(),
                labels: labels.clone(),
                start,
                name: name.to_string(),
            }) as Arc<dyn Matcher>
        })
        .collect();
    let scores =
        benchmark::real::isometry_pairs(dir, &methods, EvalSamples::All, |_, _| false).unwrap();
    let names: Vec<&str> = starts.iter().map(|s| s.0).collect();
    println!("| pair | {} |", names.join(" | "));
    println!("|---|{}", "---|".repeat(names.len()));
    for pair in scores.chunks(names.len()) {
        let cells: Vec<String> = pair.iter().map(|s| format!("{:.2}", s.d)).collect();
        println!("| {} | {} |", pair[0].pair.stem(), cells.join(" | "));
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().expect("usage: criteria SHREC10_DIR [paths]"));
    let labels = benchmark::real::isometry_labels(&dir).unwrap();
    if args.next().as_deref() == Some("paths") {
        paths(&dir, &labels);
        return;
    }
    let method: Arc<dyn Matcher> = Arc::new(Criteria {
        fm: FmMatcher::new(FmParams::default()).unwrap(),
        labels,
    });
    let scores =
        benchmark::real::isometry_pairs(&dir, &[method], EvalSamples::All, |_, _| false).unwrap();
    println!(
        "| pair | fm's D | residual, fm | residual, truth | distortion, fm | distortion, truth |"
    );
    println!("|---|---|---|---|---|---|");
    for s in &scores {
        let get = |name: &str| {
            s.diagnostics
                .iter()
                .find(|(n, _)| n == name)
                .map_or(f64::NAN, |(_, v)| *v)
        };
        println!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.4} | {:.4} |",
            s.pair.stem(),
            s.d,
            get("residual_fm"),
            get("residual_truth"),
            get("distortion_fm"),
            get("distortion_truth"),
        );
    }
}
