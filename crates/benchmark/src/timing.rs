//! The pairs the method crates' criterion benches time, built in one place so
//! that every method's time per pair is measured on the same shapes.

use crate::Result;
use creatures::{Creature, CreatureParams, Version};
use mesh_core::TriMesh;
use std::path::Path;

/// A named pair `(name, X, Y)`: the null and the shape matched to it.
pub type TimingPair = (String, TriMesh, TriMesh);

/// The procedural biped at about 25k vertices (`--vertices 25000`, seed 2010)
/// against its first pose renumbered by `i -> 7919 i mod n`, named
/// `biped-<n>`; then, for each SHREC'10 shape in `real_shapes` when `shrec10`
/// is given, its null against its first isometry, named `dog-<n>` (0002),
/// `horse-<n>` (0003) or `shape<id>-<n>`.
pub fn timing_pairs(shrec10: Option<&Path>, real_shapes: &[u16]) -> Result<Vec<TimingPair>> {
    let mut out = vec![biped_pair(Version::default(), 25000)?];
    if let Some(d) = shrec10 {
        for &shape in real_shapes {
            let x = mesh_core::io::read_mesh(d.join(format!("{shape:04}.null.0.off")))?;
            let y = mesh_core::io::read_mesh(d.join(format!("{shape:04}.isometry.1.off")))?;
            let name = match shape {
                2 => "dog".to_string(),
                3 => "horse".to_string(),
                s => format!("shape{s}"),
            };
            out.push((format!("{name}-{}", x.n_vertices()), x, y));
        }
    }
    Ok(out)
}

/// The procedural biped of creatures `version` at `vertices` requested
/// (seed 2010) against its first pose renumbered by `i -> 7919 i mod n`,
/// named `biped-<n>` (`biped-v<version>-<n>` for another version than the
/// default).
pub fn biped_pair(version: Version, vertices: usize) -> Result<TimingPair> {
    let b = creatures::build(
        Creature::Biped,
        &CreatureParams {
            vertices,
            seed: 2010,
            version,
        },
    )?;
    let n = b.null.n_vertices();
    let target = renumbered(&b.poses[0])?;
    let name = if version == Version::default() {
        format!("biped-{n}")
    } else {
        format!("biped-{version:?}-{n}").to_lowercase()
    };
    Ok((name, b.null, target))
}

/// Member `member` of the validation zoo (1-based, as `runner generate
/// --zoo` numbers its shapes; seed 2010) at `vertices` requested against
/// its first pose renumbered by `i -> 7919 i mod n`, named
/// `zoo<member>-<n>`.
pub fn zoo_pair(member: usize, vertices: usize) -> Result<TimingPair> {
    let b = creatures::zoo::build(
        member.saturating_sub(1),
        &CreatureParams {
            vertices,
            seed: 2010,
            version: Version::default(),
        },
    )?;
    let target = renumbered(&b.poses[0])?;
    Ok((
        format!("zoo{member:02}-{}", b.null.n_vertices()),
        b.null,
        target,
    ))
}

/// `pose` with its vertices renumbered by `i -> 7919 i mod n`.
fn renumbered(pose: &TriMesh) -> Result<TriMesh> {
    let n = pose.n_vertices() as u32;
    let order: Vec<u32> = (0..n).map(|i| (i * 7919) % n).collect();
    Ok(pose.permuted(&order)?)
}
