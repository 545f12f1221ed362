//! Whether fm's map of a pair exchanges sides of the null: for each
//! coordinate axis, the fraction of Y's vertices whose image and whose true
//! match lie on the same side of the null's centroid (1 for a right map, low
//! for a map that reflects that axis), and how far the null mirrored in
//! that axis lies from itself ([`mesh_core::symmetry::mirror_gap`], in mean
//! edge lengths; near zero for a shape symmetric in that axis).
//!
//!     cargo run --release -p fmap-matching --example flips -- DATA PAIR[,PAIR...]

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use dataset::{Dataset, PairKey};
use fmap_matching::{FmMatcher, FmParams};
use mesh_core::symmetry::{Axis, mirror_gap};
use mesh_core::{Matcher, Shape};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    assert!(args.len() == 2, "usage: flips DATA PAIR[,PAIR...]");
    let d = Dataset::open(std::path::Path::new(&args[0])).unwrap();
    let fm = FmMatcher::new(FmParams::default()).unwrap();
    for pair in args[1].split(',').map(|s| s.parse::<PairKey>().unwrap()) {
        let x = d.null_mesh(pair.shape).unwrap();
        let p = x.positions();
        let n = p.len() as f64;
        let centre: Vec<f64> = (0..3)
            .map(|a| p.iter().map(|q| q[a]).sum::<f64>() / n)
            .collect();
        let mirrored = [Axis::X, Axis::Y, Axis::Z].map(|a| mirror_gap(&x, a));
        let loaded = d.load(&pair).unwrap();
        let c = fm
            .correspond(
                &Shape::new("null", x.clone()),
                &Shape::new(pair.stem(), loaded.mesh.clone()),
                &mesh_core::Cancel::never(),
            )
            .unwrap();
        let mut same = [0usize; 3];
        for (py, px) in &c.pairs {
            let truth = p[loaded.labels[py.nearest_vertex(&loaded.mesh).idx()] as usize];
            let image = p[px.nearest_vertex(&x).idx()];
            for a in 0..3 {
                if (truth[a] - centre[a]).signum() == (image[a] - centre[a]).signum() {
                    same[a] += 1;
                }
            }
        }
        let m = c.pairs.len() as f64;
        println!(
            "{}: same side x {:.2} y {:.2} z {:.2}; null mirrored in x, y, z lies {:.2} {:.2} {:.2} mean edges from itself",
            pair.stem(),
            same[0] as f64 / m,
            same[1] as f64 / m,
            same[2] as f64 / m,
            mirrored[0],
            mirrored[1],
            mirrored[2],
        );
    }
}
