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

/// What a probe runs on each pair.
#[derive(Clone, Copy)]
enum Run {
    /// fm, its map returned with both criteria of its map and of the
    /// truth as diagnostics.
    Criteria,
    /// The true map, then at most this many dense rounds at the full size.
    Settled(usize),
    /// The true `C` at this size on the subsamples, fm's ZoomOut (growing
    /// by `step`) and dense rounds on from it.
    Zoomed { size: usize, step: usize },
    /// The true `C` at the hand-over size on the whole meshes, the dense
    /// rounds there and grown on as fm grows them.
    Grown,
}

/// fm's steps, or fm's criteria, beside the ground truth.
struct Probe {
    fm: FmMatcher,
    labels: Arc<HashMap<String, Vec<u32>>>,
    run: Run,
    name: String,
}

impl Matcher for Probe {
    fn name(&self) -> &str {
        &self.name
    }

    fn density(&self) -> Density {
        Density::Dense
    }

    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        self.fm.prepare(shape)
    }

    fn correspond(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        let truth = &self.labels[target.name()];
        let p = self.fm.params();
        let (x, y) = (self.fm.prepared(null)?, self.fm.prepared(target)?);
        let rounds = Rounds::new(&x, &y).until(cancel);
        let handover = zoomout::handover_size(p, rounds.size());
        let map = match self.run {
            Run::Criteria => return self.criteria(null, target, truth, &rounds, &y.sample),
            Run::Settled(n) => rounds.settle(truth.clone(), n)?.0,
            Run::Zoomed { size, step } => {
                let (px, py) = (x.phi_sample.as_ref(), y.phi_sample.as_ref());
                let it = zoomout::Iterate::start(px, py, &rounds.pull_back(truth, size))
                    .grow(px, py, handover, step, cancel)?;
                let refinement = Refinement::new(null, target, &x, &y, p, cancel)?;
                let estimate = MapEstimate {
                    c: it.c,
                    map: it.map,
                };
                refinement.run(&estimate)?.map
            }
            Run::Grown => {
                let c = rounds.pull_back(truth, handover);
                let first = rounds.first_size(truth.clone(), c, p)?;
                rounds.grow_on(first, p)?.map
            }
        };
        Ok(Correspondence::dense(&map))
    }
}

impl Probe {
    /// fm's map, with the residual and the distortion (on the first
    /// `PROBE` of Y's subsample points `sample`) of it and of `truth`.
    fn criteria(
        &self,
        null: &Shape,
        target: &Shape,
        truth: &[u32],
        rounds: &Rounds<'_>,
        sample: &[u32],
    ) -> Result<Correspondence, MatchError> {
        let out = self
            .fm
            .correspond(null, target, &mesh_core::Cancel::never())?;
        let fm_map: Vec<u32> = out
            .pairs
            .iter()
            .map(|(_, x)| x.nearest_vertex(null.mesh()).0)
            .collect();
        let residual = |t: &[u32]| rounds.residual(t, &rounds.pull_back(t, rounds.size()));
        let probe = &sample[..PROBE.min(sample.len())];
        let images =
            [fm_map.as_slice(), truth].map(|t| probe.iter().map(|&v| t[v as usize]).collect());
        let distortions = distortion::of_maps(null, target, probe, &images)?;
        Ok(out
            .with_diagnostic("residual_fm", residual(&fm_map))
            .with_diagnostic("residual_truth", residual(truth))
            .with_diagnostic("distortion_fm", distortions[0])
            .with_diagnostic("distortion_truth", distortions[1]))
    }
}

/// The truth through fm's steps, one column per start.
fn paths(dir: &std::path::Path, labels: &Arc<HashMap<String, Vec<u32>>>) {
    let fm = FmMatcher::new(FmParams::default()).unwrap();
    let starts = [
        ("settled 1", Run::Settled(1)),
        ("settled 6", Run::Settled(6)),
        ("settled 20", Run::Settled(20)),
        ("true C at 20, by 4", Run::Zoomed { size: 20, step: 4 }),
        ("true C at 20, by 1", Run::Zoomed { size: 20, step: 1 }),
        ("true C at 60, by 4", Run::Zoomed { size: 60, step: 4 }),
        ("true C at 120, by 4", Run::Zoomed { size: 120, step: 4 }),
        ("true map at 120, grown", Run::Grown),
    ];
    let methods: Vec<Arc<dyn Matcher>> = starts
        .iter()
        .map(|&(name, run)| {
            Arc::new(Probe {
                fm: fm.clone(),
                labels: labels.clone(),
                run,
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
    let labels = Arc::new(benchmark::real::isometry_labels(&dir).unwrap());
    if args.next().as_deref() == Some("paths") {
        paths(&dir, &labels);
        return;
    }
    let method: Arc<dyn Matcher> = Arc::new(Probe {
        fm: FmMatcher::new(FmParams::default()).unwrap(),
        labels,
        run: Run::Criteria,
        name: "fm-criteria".to_string(),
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
