//! How spread out each of a mesh's first cotangent eigenfunctions is: its
//! participation `1 / sum_i m_i phi_i^4` (mass divided by the area, `phi`
//! orthonormal for it), 1 for the constant function and about the mass
//! fraction of its support for a function concentrated on a few vertices,
//! as the modes a spike of shot noise adds are. One line per mesh: the
//! eigenfunctions below `threshold` and their participation.
//!
//!     cargo run --release -p fmap-matching --example localized -- K THRESHOLD MESH...

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use fmap_matching::spectral::Spectral;
use mesh_core::Shape;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    assert!(args.len() >= 3, "usage: localized K THRESHOLD MESH...");
    let k: usize = args[0].parse().unwrap();
    let threshold: f64 = args[1].parse().unwrap();
    let spike = fmap_matching::FmParams::default().spike_ratio;
    for path in &args[2..] {
        let mesh = mesh_core::io::read_mesh(path).unwrap();
        let topo = mesh.topology();
        let mut ratios = fmap_matching::outliers::spike_ratios(&mesh, &topo);
        ratios.sort_by(|a, b| b.total_cmp(a));
        println!(
            "{path}: spike ratios, largest ten {:?}, above {spike} (fm's default): {}",
            ratios
                .iter()
                .take(10)
                .map(|r| format!("{r:.2}"))
                .collect::<Vec<_>>(),
            ratios.iter().filter(|&&r| r > spike).count()
        );
        let shape = Shape::new(path.clone(), mesh);
        let s = Spectral::new(&shape, k, &mesh_core::Cancel::never()).unwrap();
        let participation: Vec<f64> = (0..k)
            .map(|j| {
                let q: f64 = (0..s.n()).map(|i| s.mass[i] * s.phi[(i, j)].powi(4)).sum();
                1.0 / q.max(1e-300)
            })
            .collect();
        let low: Vec<String> = participation
            .iter()
            .enumerate()
            .filter(|(_, p)| **p < threshold)
            .map(|(j, p)| format!("{j}:{p:.4}"))
            .collect();
        let mut sorted = participation.clone();
        sorted.sort_by(f64::total_cmp);
        println!(
            "{path}: {} below {threshold} [{}]; smallest five {:?}",
            low.len(),
            low.join(" "),
            sorted
                .iter()
                .take(5)
                .map(|p| format!("{p:.4}"))
                .collect::<Vec<_>>()
        );
    }
}
