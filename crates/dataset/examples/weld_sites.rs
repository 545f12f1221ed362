//! The topology class's weld sites on a null, best first: the two ends (vertex
//! and position), their straight-line gap and their geodesic distance.
//!
//!     cargo run --release -p dataset --example weld_sites -- NULL.off

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use dataset::NullShape;
use dataset::weld::weld_sites;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    assert!(args.len() == 1, "usage: weld_sites NULL.off");
    let mesh = mesh_core::io::read_mesh(&args[0]).unwrap();
    let null = NullShape::new(&args[0], mesh).unwrap();
    let p = null.mesh.positions();
    for s in weld_sites(&null, 5).unwrap() {
        let at = |v: u32| {
            let q = p[v as usize];
            format!("{v} ({:.1}, {:.1}, {:.1})", q[0], q[1], q[2])
        };
        println!(
            "{} -- {}: gap {:.2}, geodesic {:.1}",
            at(s.p),
            at(s.q),
            s.euclidean,
            s.geodesic
        );
    }
}
