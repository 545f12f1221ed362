//! From a subsample map and its `C` to the dense map on the whole meshes:
//! the dense rounds ([`crate::rounds`]) and the repairs after them, mixed
//! orientations ([`crate::unmix`]), torn maps ([`crate::tears`]) and
//! reflected parts ([`crate::reflections`]); or, as an option, the coupled
//! refinement ([`crate::coupled`]).
//!
//! What the repairs read of the pair (the rounds' bases, X's normals, both
//! topologies, the null's mirror map) is set up once per pair in
//! [`Refinement::new`] and shared by every map refined.

use crate::params::FmParams;
use crate::prepare::Prepared;
use crate::rounds::{Grown, Rounds};
use crate::twists;
use crate::unmix::mixed_orientation;
use crate::{MapEstimate, coupled, reflections, tears, unmix};
use faer::Mat;
use mesh_core::geometry::Vec3;
use mesh_core::{Cancel, MatchError, Shape, Topology};
use std::sync::Arc;

/// A dense map, its `C` and the figures its refinement went by.
pub struct Refined {
    /// Each vertex of Y, its image on X.
    pub map: Vec<u32>,
    /// `C` at the pair's full size.
    pub c: Mat<f64>,
    /// Named figures of the rounds and the repairs.
    pub diagnostics: Vec<(&'static str, f64)>,
}

/// A map partly refined ([`Refinement::preview`]).
pub enum Preview {
    /// After the dense rounds at the subsample's size.
    Rounds(Grown),
    /// Refined to the end (the coupled refinement).
    Done(Refined),
}

impl Preview {
    /// Each vertex of Y, its image on X so far.
    pub fn map(&self) -> &[u32] {
        match self {
            Preview::Rounds(g) => &g.map,
            Preview::Done(r) => &r.map,
        }
    }
}

/// The share of Y's subsample points that `other` sends to the mirror
/// image of their image under `first` (both maps from Y's subsample to
/// X's), read by X's subsample cells: the same cell or one sharing an edge
/// with it.
pub fn mirrored_agreement(x: &Prepared, mirror: &[u32], first: &[u32], other: &[u32]) -> f64 {
    let agree = first
        .iter()
        .zip(other)
        .filter(|&(&a, b)| {
            let image = mirror[x.sample[a as usize] as usize];
            x.adjacent[x.cell[image as usize] as usize].contains(b)
        })
        .count();
    agree as f64 / first.len().max(1) as f64
}

/// One pair's set-up for refining its maps.
pub struct Refinement<'a> {
    null: &'a Shape,
    target: &'a Shape,
    x: &'a Prepared,
    y: &'a Prepared,
    p: &'a FmParams,
    /// The dense rounds (not with the coupled refinement).
    rounds: Option<Rounds<'a>>,
    normals: Vec<Vec3>,
    topo_x: Arc<Topology>,
    topo_y: Arc<Topology>,
    mirror: Arc<Option<Vec<u32>>>,
    /// X's mean edge length.
    edge_x: f64,
    /// Checked before each stage that does not check it itself.
    cancel: Cancel,
}

impl<'a> Refinement<'a> {
    /// The set-up for the pair `null`, `target` (prepared as `x`, `y`).
    pub fn new(
        null: &'a Shape,
        target: &'a Shape,
        x: &'a Prepared,
        y: &'a Prepared,
        p: &'a FmParams,
        cancel: &Cancel,
    ) -> Result<Self, MatchError> {
        let topo_x = null.topology()?;
        Ok(Self {
            null,
            target,
            x,
            y,
            p,
            rounds: (p.coupled_rounds == 0).then(|| Rounds::new(x, y).until(cancel)),
            normals: null.mesh().vertex_normals(),
            edge_x: mesh_core::mesh::mean_edge_length(null.mesh().positions(), &topo_x.edges),
            topo_x,
            topo_y: target.topology()?,
            mirror: unmix::mirror(null)?,
            cancel: cancel.clone(),
        })
    }

    /// The chosen map with its twisted parts placed again ([`twists`],
    /// with `untwist`), and the diagnostics: the passes kept and the
    /// share of faces the map then turns against the majority
    /// (`mixed_orientation_final`); stopped with [`MatchError::Stopped`]
    /// once the run's cancel says so.
    pub fn finished(&self, refined: Refined) -> Result<Refined, MatchError> {
        let Refined {
            mut map,
            mut c,
            mut diagnostics,
        } = refined;
        let (x_mesh, y_mesh) = (self.null.mesh(), self.target.mesh());
        if self.p.untwist {
            let twists = twists::Twists {
                x: x_mesh,
                normals_x: &self.normals,
                y: y_mesh,
                topo_y: &self.topo_y,
                scale: (self.x.spectral.area / self.y.spectral.area).sqrt(),
                edge_x: self.edge_x,
            };
            let (untwisted, passes) = twists.untwisted(&map, &self.cancel)?;
            diagnostics.push(("untwist_passes", passes as f64));
            if passes > 0 {
                if let Some(rounds) = &self.rounds {
                    c = rounds.pull_back(&untwisted, rounds.size());
                }
                map = untwisted;
            }
        }
        diagnostics.push((
            "mixed_orientation_final",
            mixed_orientation(x_mesh, &self.normals, y_mesh, &map),
        ));
        Ok(Refined {
            map,
            c,
            diagnostics,
        })
    }

    /// The dense map grown from `estimate`: each vertex of Y first to the
    /// image of its subsample cell, then refined.
    pub fn run(&self, estimate: &MapEstimate) -> Result<Refined, MatchError> {
        self.complete(self.preview(estimate)?)
    }

    /// Whether the dense rounds grow a map at `estimate`'s size on to a
    /// larger one.
    pub fn grows(&self, estimate: &MapEstimate) -> bool {
        self.rounds
            .as_ref()
            .is_some_and(|r| estimate.c.nrows() < r.size())
    }

    /// The first part of [`run`](Self::run): the dense rounds at the
    /// subsample's size (the whole coupled refinement, with it).
    pub fn preview(&self, estimate: &MapEstimate) -> Result<Preview, MatchError> {
        let map: Vec<u32> = self
            .y
            .cell
            .iter()
            .map(|&cell| self.x.sample[estimate.map[cell as usize] as usize])
            .collect();
        let c = estimate.c.clone();
        match &self.rounds {
            Some(rounds) => Ok(Preview::Rounds(rounds.first_size(map, c, self.p)?)),
            None => {
                let (state, energies) = coupled::from_dense(self.x, self.y, map, c, self.p)?;
                Ok(Preview::Done(Refined {
                    map: state.t21,
                    c: state.c12,
                    diagnostics: vec![
                        ("coupled_rounds", (energies.len() - 1) as f64),
                        ("coupled_energy_start", energies[0]),
                        ("coupled_energy_end", energies[energies.len() - 1]),
                    ],
                }))
            }
        }
    }

    /// The rest of [`run`](Self::run): the rounds grown on to the pair's
    /// full size, then the repairs.
    pub fn complete(&self, preview: Preview) -> Result<Refined, MatchError> {
        match (preview, &self.rounds) {
            (Preview::Rounds(first), Some(rounds)) => self.repaired(rounds, first),
            (Preview::Rounds(first), None) => Ok(Refined {
                map: first.map,
                c: first.c,
                diagnostics: Vec::new(),
            }),
            (Preview::Done(refined), _) => Ok(refined),
        }
    }

    /// The dense rounds on from their first size, then the repairs.
    fn repaired(&self, rounds: &Rounds<'_>, first: Grown) -> Result<Refined, MatchError> {
        let (p, x_mesh, y_mesh) = (self.p, self.null.mesh(), self.target.mesh());
        let normals = &self.normals;
        let mut diagnostics = Vec::new();
        // Dense rounds at each size from the subsample's up to K.
        let kx = rounds.size();
        let grown = rounds.grow_on(first, p)?;
        let (mut map, mut c, first) = (grown.map, grown.c, grown.first);
        diagnostics.push(("candidates_per_vertex", grown.candidates_per_vertex));
        diagnostics.push(("dense_rounds", grown.rounds as f64));
        // A map that mixes the orientations: the parts read the other way
        // sent to their mirror images, then the rounds again; kept if it
        // then keeps one reading as a good map does.
        let mut mixed = mixed_orientation(x_mesh, normals, y_mesh, &map);
        diagnostics.push(("mixed_orientation", mixed));
        if mixed > p.unmix_above
            && let Some(mirror) = &*self.mirror
        {
            let mended = unmix::unmixed(
                x_mesh,
                normals,
                y_mesh,
                &self.topo_y,
                &map,
                mirror,
                unmix::ROUNDS,
            );
            let (mended, mended_c) = rounds.settle(mended, p.dense_rounds)?;
            let after = mixed_orientation(x_mesh, normals, y_mesh, &mended);
            diagnostics.push(("mixed_orientation_mended", after));
            if after < unmix::ACCEPT_BELOW {
                map = mended;
                c = mended_c;
                mixed = after;
            }
        }
        // A map torn into pieces: grown again from its largest piece, kept
        // if that piece grows and the embeddings fit better.
        let tears = tears::Tears::new(x_mesh, &self.topo_x, y_mesh, &self.topo_y, p.tear);
        let torn = tears.pieces(&map);
        let share = torn.largest_share();
        diagnostics.push(("largest_piece", share));
        if share < p.regrow_below {
            let (grown, grown_c) = rounds.settle(tears.regrown(&torn, &map), p.dense_rounds)?;
            let grown_share = tears.pieces(&grown).largest_share();
            let (before, after) = (
                rounds.residual(&map, &rounds.pull_back(&map, kx)),
                rounds.residual(&grown, &grown_c),
            );
            diagnostics.push(("largest_piece_regrown", grown_share));
            diagnostics.push(("residual", before));
            diagnostics.push(("residual_regrown", after));
            if grown_share > share && after < before {
                mixed = mixed_orientation(x_mesh, normals, y_mesh, &grown);
                map = grown;
                c = grown_c;
            }
        }
        // Parts read the other way at the scale of a ball of rings, sent to
        // their mirror images when that makes a better map.
        if let Some(mirror) = &*self.mirror {
            let mending = reflections::Mending {
                x: x_mesh,
                normals_x: normals,
                mirror,
                lambda_x: &self.x.spectral.values,
                lambda_y: &self.y.spectral.values,
                rings: reflections::rings_for(y_mesh.n_vertices(), p.reflection_scale),
                above: p.mend_reflected_above,
                dense_rounds: p.dense_rounds,
            };
            if let Some((mended, mended_c)) =
                mending.mend(y_mesh, &self.topo_y, rounds, &map, &mut diagnostics)?
            {
                mixed = mixed_orientation(x_mesh, normals, y_mesh, &mended);
                map = mended;
                c = mended_c;
            }
        }
        // A grown map that mixed in the other orientation: keep the map it
        // grew from if that one is more consistently oriented.
        if let Some((first_map, first_c)) = first {
            let start = mixed_orientation(x_mesh, normals, y_mesh, &first_map);
            diagnostics.push(("mixed_orientation_grown", mixed));
            diagnostics.push(("mixed_orientation_first", start));
            if start < mixed {
                map = first_map;
                c = first_c;
            }
        }
        Ok(Refined {
            map,
            c,
            diagnostics,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FmMatcher, FmParams};
    use mesh_core::{shapes, symmetry};

    #[test]
    fn a_map_and_its_mirror_image_agree_under_the_mirror() {
        // The icosphere is its own mirror image under x -> -x.
        let mesh = shapes::icosphere(3, 1.0);
        let mirror = symmetry::mirror_map(&mesh, Some(symmetry::Axis::X), 1.0)
            .unwrap_or_else(|e| panic!("{e}"))
            .map;
        let fm = FmMatcher::new(FmParams {
            subsample: 200,
            ..FmParams::default()
        })
        .unwrap_or_else(|e| panic!("{e}"));
        let x = fm
            .prepared(&Shape::new("x", mesh))
            .unwrap_or_else(|e| panic!("{e}"));
        let identity: Vec<u32> = (0..x.sample.len() as u32).collect();
        let mirrored: Vec<u32> = x
            .sample
            .iter()
            .map(|&v| x.cell[mirror[v as usize] as usize])
            .collect();
        assert_eq!(mirrored_agreement(&x, &mirror, &identity, &mirrored), 1.0);
        // The map itself is its mirror image only near the plane x = 0.
        let itself = mirrored_agreement(&x, &mirror, &identity, &identity);
        assert!(itself < 0.3, "{itself}");
    }
}
