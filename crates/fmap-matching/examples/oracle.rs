//! How well a nearest-neighbour point map can do in fm's spectral embedding
//! on the real SHREC'10 isometry pairs: the functional map is taken from the
//! ground truth itself (`C = Phi_Y^T M_Y Phi_X[gt]`, the projection of the
//! true map onto the first `K` eigenfunctions) and every vertex of Y goes to
//! its nearest neighbour over all of X in the embedding `Phi_X C^T`, as fm's
//! dense map does with its own `C`. Each pair is scored with the paper's
//! measure next to fm's own result.
//!
//!     cargo run --release -p fmap-matching --example oracle -- ../shared/data/shrec10 [K]

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use benchmark::EvalSamples;
use dataset::{Class, Dataset, PairKey};
use faer::Mat;
use fmap_matching::{FmMatcher, FmParams, zoomout};
use mesh_core::{Correspondence, Density, MatchError, Matcher, Shape};
use std::collections::HashMap;
use std::sync::Arc;

/// The nearest-neighbour map of the ground truth's functional map.
struct Oracle {
    fm: FmMatcher,
    labels: HashMap<String, Vec<u32>>,
}

impl Matcher for Oracle {
    fn name(&self) -> &str {
        "oracle"
    }

    fn density(&self) -> Density {
        Density::Dense
    }

    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        self.fm.prepare(shape)
    }

    fn correspond(&self, null: &Shape, target: &Shape) -> Result<Correspondence, MatchError> {
        let gt = &self.labels[target.name()];
        let (x, y) = (self.fm.prepared(null)?, self.fm.prepared(target)?);
        let k = self.fm.params().k_max;
        let (px, py) = (&x.spectral.phi, &y.spectral.phi);
        let weighted = Mat::from_fn(gt.len(), k, |v, i| py[(v, i)] * y.spectral.mass[v]);
        let pulled = Mat::from_fn(gt.len(), k, |v, j| px[(gt[v] as usize, j)]);
        let c = weighted.transpose() * &pulled;
        let carried = px.subcols(0, k) * c.transpose();
        let map = zoomout::nearest_rows(py.subcols(0, k), carried.as_ref());
        Ok(Correspondence::dense(&map))
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().expect("usage: oracle SHREC10_DIR [K]"));
    let k: usize = args.next().map_or(100, |s| s.parse().unwrap());
    let d = Dataset::open(&dir).unwrap();
    let mut labels = HashMap::new();
    for shape in [2u16, 3] {
        for strength in 1..=5 {
            let pair = PairKey {
                shape,
                class: Class::Isometry,
                strength,
            };
            labels.insert(pair.stem(), d.load(&pair).unwrap().labels);
        }
    }
    let params = FmParams {
        k_max: k,
        ..FmParams::default()
    };
    let fm = FmMatcher::new(params).unwrap();
    let oracle = Oracle {
        fm: fm.clone(),
        labels,
    };
    let methods: [Arc<dyn Matcher>; 2] = [Arc::new(fm), Arc::new(oracle)];
    let scores =
        benchmark::real::isometry_pairs(&dir, &methods, EvalSamples::All, |_, _| false).unwrap();
    println!("| pair | fm, K = {k} | nearest neighbours of the true C |");
    println!("|---|---|---|");
    let mut sums = [0.0; 2];
    for pair in scores.chunks(2) {
        println!(
            "| {} | {:.2} | {:.2} |",
            pair[0].pair.stem(),
            pair[0].d,
            pair[1].d
        );
        sums[0] += pair[0].d;
        sums[1] += pair[1].d;
    }
    let n = (scores.len() / 2) as f64;
    println!("| average | {:.2} | {:.2} |", sums[0] / n, sums[1] / n);
}
