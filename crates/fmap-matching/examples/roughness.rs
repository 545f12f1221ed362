//! How much rougher each transformed shape of a dataset is than its null,
//! at the null's resolution ([`fmap_matching::denoise::roughness_ratio`]),
//! and whether fm smooths the pair's bases for it (above fm's default
//! `denoise_ratio`). One line per class: the smallest and largest ratio and
//! the pairs above the threshold.
//!
//!     cargo run --release -p fmap-matching --example roughness -- DATA

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use dataset::{Class, Dataset};
use fmap_matching::denoise::roughness_ratio;

fn main() {
    let dir = std::env::args().nth(1).expect("usage: roughness DATA");
    let data = Dataset::open(std::path::Path::new(&dir)).unwrap();
    let threshold = fmap_matching::FmParams::default().denoise_ratio;
    let nulls: std::collections::BTreeMap<u16, _> = data
        .nulls()
        .keys()
        .filter_map(|&shape| {
            let x = data.null_mesh(shape).ok()?;
            let topo = x.topology();
            Some((shape, (x, topo)))
        })
        .collect();
    for class in Class::ALL {
        let mut ratios = Vec::new();
        let mut above = Vec::new();
        for entry in data.pairs().iter().filter(|e| e.key.class == class) {
            let key = &entry.key;
            let (Some((x, tx)), Ok(pair)) = (nulls.get(&key.shape), data.load(key)) else {
                continue;
            };
            let r = roughness_ratio(x, tx, &pair.mesh, &pair.mesh.topology());
            if r > threshold {
                above.push(format!("{} {r:.2}", key.stem()));
            }
            ratios.push(r);
        }
        if ratios.is_empty() {
            continue;
        }
        let (lo, hi) = ratios.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| {
            (lo.min(r), hi.max(r))
        });
        println!(
            "{class:?}: {} pairs, ratio {lo:.2} to {hi:.2}; above {threshold}: {}",
            ratios.len(),
            if above.is_empty() {
                "none".to_string()
            } else {
                above.join(", ")
            }
        );
    }
}
