//! How well a nearest-neighbour point map can do in fm's spectral embedding
//! on the real SHREC'10 isometry pairs: the functional map is taken from the
//! ground truth itself (`C = Phi_Y^T M_Y Phi_X[gt]`, the projection of the
//! true map onto the first `K` eigenfunctions) and every vertex of Y goes to
//! its nearest neighbour over all of X in the embedding `Phi_X C^T`, as fm's
//! dense map does with its own `C`. Each pair is scored with the paper's
//! measure next to fm's own result.
//!
//!     cargo run --release -p fmap-matching --example oracle -- ../shared/data/shrec10 [K] [RINGS] [oracle]

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use benchmark::EvalSamples;
use faer::Mat;
use fmap_matching::{FmMatcher, FmParams, precise, rows_of, zoomout};
use mesh_core::{Correspondence, Density, MatchError, Matcher, Shape};
use std::collections::HashMap;
use std::sync::Arc;

/// The nearest-neighbour map of the ground truth's functional map, and with
/// `rings > 0` its vertex-to-point refinement ([`fmap_matching::precise`]).
struct Oracle {
    fm: FmMatcher,
    labels: HashMap<String, Vec<u32>>,
    rings: usize,
}

impl Matcher for Oracle {
    fn name(&self) -> &str {
        if self.rings == 0 {
            "oracle"
        } else {
            "oracle-precise"
        }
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
        _cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        let gt = &self.labels[target.name()];
        let (x, y) = (self.fm.prepared(null)?, self.fm.prepared(target)?);
        let k = self.fm.params().k_max;
        let (px, py) = (&x.spectral.phi, &y.spectral.phi);
        let weighted = Mat::from_fn(gt.len(), k, |v, i| py[(v, i)] * y.spectral.mass[v]);
        let pulled = Mat::from_fn(gt.len(), k, |v, j| px[(gt[v] as usize, j)]);
        let c = weighted.transpose() * &pulled;
        let carried = px.subcols(0, k) * c.transpose();
        let map = zoomout::nearest_rows(py.subcols(0, k), carried.as_ref());
        if self.rings == 0 {
            return Ok(Correspondence::dense(&map));
        }
        let q = rows_of(carried.as_ref());
        let p = rows_of(py.subcols(0, k));
        let surface = precise::EmbeddedSurface::new(null.mesh(), &q, k);
        let topo = null.topology()?;
        let points = precise::precise_map(&surface, &topo, &p, &map, self.rings);
        Ok(precise::dense_correspondence(points))
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().expect("usage: oracle SHREC10_DIR [K]"));
    let k: usize = args.next().map_or(100, |s| s.parse().unwrap());
    let labels = benchmark::real::isometry_labels(&dir).unwrap();
    let rings: usize = args.next().map_or(2, |s| s.parse().unwrap());
    let params = FmParams {
        k_max: k,
        k_base: k,
        ..FmParams::default()
    };
    let fm = FmMatcher::new(params).unwrap();
    let fm_precise = FmMatcher::new(FmParams {
        precise_rings: rings,
        ..params
    })
    .unwrap();
    let oracle = |rings| Oracle {
        fm: fm.clone(),
        labels: labels.clone(),
        rings,
    };
    let methods: [Arc<dyn Matcher>; 4] = [
        Arc::new(fm.clone()),
        Arc::new(fm_precise),
        Arc::new(oracle(0)),
        Arc::new(oracle(rings)),
    ];
    // `oracle` as a third argument: the true C's nearest neighbours alone.
    if args.next().as_deref() == Some("oracle") {
        let only = [methods[2].clone()];
        let scores =
            benchmark::real::isometry_pairs(&dir, &only, EvalSamples::All, |_, _| false).unwrap();
        println!("| pair | nearest neighbours of the true C, K = {k} |\n|---|---|");
        for s in &scores {
            println!("| {} | {:.2} |", s.pair.stem(), s.d);
        }
        let mean = scores.iter().map(|s| s.d).sum::<f64>() / scores.len() as f64;
        println!("| average | {mean:.2} |");
        return;
    }
    let scores =
        benchmark::real::isometry_pairs(&dir, &methods, EvalSamples::All, |_, _| false).unwrap();
    println!(
        "| pair | fm, K = {k} | fm, precise ({rings} rings) | nearest neighbours of the true C | precise map of the true C |"
    );
    println!("|---|---|---|---|---|");
    let mut sums = [0.0; 4];
    for pair in scores.chunks(4) {
        println!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} |",
            pair[0].pair.stem(),
            pair[0].d,
            pair[1].d,
            pair[2].d,
            pair[3].d
        );
        for i in 0..4 {
            sums[i] += pair[i].d;
        }
    }
    let n = (scores.len() / 4) as f64;
    println!(
        "| average | {:.2} | {:.2} | {:.2} | {:.2} |",
        sums[0] / n,
        sums[1] / n,
        sums[2] / n,
        sums[3] / n
    );
}
