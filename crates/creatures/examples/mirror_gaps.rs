//! How far each default creature, reflected in each coordinate plane through
//! its centroid, lies from itself ([`mesh_core::symmetry::mirror_gap`], in
//! mean edge lengths): near zero across the creatures' plane of symmetry
//! (x), large where the shape has a front and a back (z) or a top and a
//! bottom (y).
//!
//!     cargo run --release -p creatures --example mirror_gaps [VERTICES [DIR [VERSION]]]
//!     cargo run --release -p creatures --example mirror_gaps MESH...
//!
//! With `DIR` (`-` for none), each null is also written there as
//! `NAME.off`; `VERSION` is the creatures' version (default the default
//! dataset's); given meshes
//! (any file with an extension), the same figures for each of them (e.g.
//! TOSCA's david0, to compare with a real human).

#![allow(clippy::unwrap_used)] // an example: a failure ends it

use creatures::{Creature, CreatureParams};
use mesh_core::symmetry::{Axis, mirror_gap};

fn main() {
    let files: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| std::path::Path::new(a).extension().is_some())
        .collect();
    if !files.is_empty() {
        for f in files {
            let mesh = mesh_core::io::read_mesh(&f).unwrap();
            let [x, y, z] = [Axis::X, Axis::Y, Axis::Z].map(|a| mirror_gap(&mesh, a));
            println!(
                "{f}: {} vertices; reflected in x {x:.2}, y {y:.2}, z {z:.2} mean edges",
                mesh.n_vertices()
            );
        }
        return;
    }
    let vertices = std::env::args().nth(1).map_or(3000, |s| s.parse().unwrap());
    let dir = std::env::args()
        .nth(2)
        .filter(|d| d != "-")
        .map(std::path::PathBuf::from);
    let version = std::env::args()
        .nth(3)
        .map_or(creatures::Version::default(), |v| v.parse().unwrap());
    for c in Creature::ALL {
        let built = creatures::build(
            c,
            &CreatureParams {
                vertices,
                seed: 2010,
                version,
            },
        )
        .unwrap();
        if let Some(d) = &dir {
            mesh_core::io::write_mesh(&built.null, d.join(format!("{}.off", c.name()))).unwrap();
        }
        let [x, y, z] = [Axis::X, Axis::Y, Axis::Z].map(|a| mirror_gap(&built.null, a));
        println!(
            "{}: {} vertices; reflected in x {x:.2}, y {y:.2}, z {z:.2} mean edges",
            c.name(),
            built.null.n_vertices()
        );
    }
}
