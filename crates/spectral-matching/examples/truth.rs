//! What SM's embedding allows, measured with the ground truth: for each pair,
//! SM as it runs, and the map SM would give if the orthogonal transform
//! between the embeddings were known (the Procrustes solution of the true
//! correspondence, in `k` and then in `refine_k` dimensions, followed by the
//! same nearest-neighbour assignment). The second is the floor of the
//! embedding itself: what no alignment or registration step can beat. Each
//! pair also prints the residual SM chooses its registration by (the
//! symmetric mean squared nearest distance of the refined embeddings), for
//! SM's map and for the true map refined the same way (a wrong map with the
//! smaller residual is one no selection by residual can avoid), and how the
//! first eigenvectors of Y correlate with those of X carried through the
//! truth (the best partner's index and correlation).
//!
//!     cargo run --release -p spectral-matching --example truth -- DATA CLASS[,CLASS] [sm1|sm2] [SHAPES]

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use benchmark::EvalSamples;
use benchmark::sweep::{Method, Settings, Silent, Sweep};
use dataset::{Class, Dataset, PairKey};
use mesh_core::knn::NearestNeighbors;
use mesh_core::{Correspondence, Density, MatchError, Matcher, Shape};
use spectral_matching::{SmParams, SpectralMatcher, em};
use std::collections::HashMap;
use std::sync::Arc;

/// SM's nearest-neighbour assignment after the true correspondence's
/// Procrustes transform.
struct Truth {
    sm: SpectralMatcher,
    labels: HashMap<String, Vec<u32>>,
}

impl Matcher for Truth {
    fn name(&self) -> &str {
        "truth"
    }

    fn density(&self) -> Density {
        Density::Dense
    }

    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        self.sm.prepare(shape)
    }

    fn correspond(
        &self,
        null: &Shape,
        target: &Shape,
        _cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        let gt = &self.labels[target.name()];
        let p = self.sm.params();
        let k = p.k;
        let x = self.sm.embedding(null)?;
        let y = self.sm.embedding(target)?;
        let correlations = correlations(&x, &y, k, gt);
        let mut map = Vec::new();
        for dim in [k, p.refine_k] {
            let xd = self.sm.embedding_with(null, dim)?;
            let yd = self.sm.embedding_with(target, dim)?;
            let r = em::procrustes(&xd, &yd, dim, gt);
            let moved = em::transform(&r, dim, &yd);
            let tree = NearestNeighbors::new(&xd, dim);
            map = moved
                .chunks_exact(dim)
                .map(|c| tree.nearest(c).map_or(0, |(i, _)| i))
                .collect();
        }
        // The residual SM minimizes, of the refined true map.
        let (ix, iy) = (
            spectral_matching::samples(null)?,
            spectral_matching::samples(target)?,
        );
        let start = em::procrustes(&x, &y, k, gt);
        let refinement = spectral_matching::Refinement::new(&self.sm, null, target, &ix, &iy)?;
        let refined = refinement.run(start)?;
        let mut c = Correspondence::dense(&map).with_diagnostic("residual", refined.residual);
        for (j, (i, r)) in correlations.into_iter().enumerate() {
            c = c
                .with_diagnostic(&format!("partner_{j}"), i as f64)
                .with_diagnostic(&format!("corr_{j}"), r);
        }
        Ok(c)
    }
}

/// For each column `j` of `y`, the column `i` of `x` carried through `gt`
/// with the largest `|corr|`, and that value.
fn correlations(x: &[f64], y: &[f64], k: usize, gt: &[u32]) -> Vec<(usize, f64)> {
    let n = gt.len();
    let column = |e: &[f64], c: usize, rows: &mut dyn Iterator<Item = usize>| -> Vec<f64> {
        let v: Vec<f64> = rows.map(|r| e[r * k + c]).collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        let norm = v.iter().map(|a| (a - mean).powi(2)).sum::<f64>().sqrt();
        v.iter().map(|a| (a - mean) / norm.max(1e-300)).collect()
    };
    let xs: Vec<Vec<f64>> = (0..k)
        .map(|i| column(x, i, &mut gt.iter().map(|&g| g as usize)))
        .collect();
    (0..k)
        .map(|j| {
            let yj = column(y, j, &mut (0..n));
            (0..k)
                .map(|i| (i, xs[i].iter().zip(&yj).map(|(a, b)| a * b).sum::<f64>()))
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                .unwrap()
        })
        .collect()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let usage = "usage: truth DATA CLASS[,CLASS] [sm1|sm2] [SHAPES]";
    let dir = std::path::PathBuf::from(args.next().expect(usage));
    let classes: Vec<Class> = args
        .next()
        .expect(usage)
        .split(',')
        .map(|c| c.parse::<Class>().unwrap())
        .collect();
    let which = args.next().unwrap_or_else(|| "sm1".into());
    let shapes: Vec<u16> = args.next().map_or(vec![1, 2, 3], |s| {
        s.split(',').map(|v| v.parse().unwrap()).collect()
    });
    let data = Dataset::open(&dir).unwrap();
    let mut keys = Vec::new();
    let mut labels = HashMap::new();
    for &shape in &shapes {
        for &class in &classes {
            for strength in 1..=5 {
                let key = PairKey {
                    shape,
                    class,
                    strength,
                };
                let Ok(pair) = data.load(&key) else { continue };
                labels.insert(key.stem(), pair.labels);
                keys.push(key);
            }
        }
    }
    let sm = match which.as_str() {
        "sm2" => SpectralMatcher::sm2(SmParams::default()),
        _ => SpectralMatcher::sm1(SmParams::default()),
    }
    .unwrap();
    let truth = Truth {
        sm: sm.clone(),
        labels,
    };
    let methods = [Method::new(Arc::new(sm)), Method::new(Arc::new(truth))];
    let settings = Settings {
        eval_samples: EvalSamples::All,
        ..Settings::default()
    };
    let records = Sweep::new(&data, &methods, keys)
        .settings(settings)
        .run(&Silent)
        .unwrap();
    let mut rows: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for r in &records {
        let d = r.score.as_ref().map_or(f64::NAN, |s| s.d);
        let row = rows.entry(r.pair.clone()).or_default();
        row.push(format!("{d:.2}"));
        if let Some((_, residual)) = r.diagnostics.iter().find(|(n, _)| n == "residual") {
            row.push(format!("{residual:.3}"));
        }
        if r.method == "truth" {
            let corr: Vec<String> = r.diagnostics[1..]
                .chunks(2)
                .map(|c| format!("{}:{:+.2}", c[0].1, c[1].1))
                .collect();
            row.push(corr.join(" "));
        }
    }
    println!(
        "| pair | {which} | its residual | truth's transform | the true map's residual | best partner:corr of Y's eigenvectors 0.. |"
    );
    println!("|---|---|---|---|---|---|");
    for (pair, row) in rows {
        println!("| {pair} | {} |", row.join(" | "));
    }
}
