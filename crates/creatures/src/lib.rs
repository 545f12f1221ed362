//! # creatures
//!
//! Procedural null shapes for the embedded default dataset: a biped, a
//! quadruped and a long-necked quadruped, in the spirit of TOSCA's human, dog
//! and horse, each with five near-isometric poses.
//!
//! 1. A box-model cage ([`cage`]): a torso grid with limbs, neck and tail
//!    extruded ring by ring from blocks of its faces ([`body`]); the right-hand
//!    chains are mirrored, so the cage is symmetric under `x -> -x`.
//! 2. Catmull-Clark subdivision ([`subdivide`]): one step, an optional bilinear
//!    split (finer resolution steps), further steps; quads split along the
//!    shorter diagonal. The result is a closed genus-0 manifold of
//!    near-square quads, hence well-shaped triangles.
//! 3. Exact symmetry: each vertex is paired with the vertex nearest its mirror
//!    image and the pair is made exactly symmetric.
//! 4. Poses ([`pose`]): joints of the cage turned rigidly, the posed cage
//!    subdivided by the same scheme, so the poses share the null's vertex order
//!    and triangulation.
//! 5. Scale: every creature is scaled to a fixed size (square root of area),
//!    on TOSCA's scale.
//!
//! The bodies have versions ([`Version`]): a version and a seed give the
//! same creatures again, so a dataset made of them stays reproducible when
//! a later version changes a body. The validation zoo ([`zoo`]) draws
//! further creatures from seeded body plans, for judging methods on shapes
//! they were not tuned on.

pub mod body;
pub mod cage;
pub mod pose;
pub mod subdivide;
pub mod zoo;

use mesh_core::geometry::{self, Vec3};
use mesh_core::knn::NearestNeighbors;
use mesh_core::{MeshError, TriMesh};
use std::fmt;
use std::str::FromStr;

/// The body plans.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Creature {
    /// A humanoid.
    Biped,
    /// A dog-like quadruped.
    Quadruped,
    /// A long-necked, long-legged quadruped.
    LongNeck,
}

impl Creature {
    /// All creatures, in the order of the default dataset's shape ids.
    pub const ALL: [Creature; 3] = [Creature::Biped, Creature::Quadruped, Creature::LongNeck];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Creature::Biped => "biped",
            Creature::Quadruped => "quadruped",
            Creature::LongNeck => "longneck",
        }
    }

    /// The square root of the surface area every build is scaled to (TOSCA's
    /// david0: 126, dog0: 133).
    pub fn size(self) -> f64 {
        match self {
            Creature::Biped => 150.0,
            Creature::Quadruped => 140.0,
            Creature::LongNeck => 180.0,
        }
    }

    /// The cage and chains of `version`.
    pub fn body(self, version: Version) -> body::Body {
        match (self, version) {
            (Creature::Biped, Version::V1) => body::biped(),
            (Creature::Biped, Version::V2 | Version::V3) => body::biped_with_front(),
            (Creature::Quadruped, Version::V3) => body::quadruped_with_head(),
            (Creature::Quadruped, _) => body::quadruped(),
            (Creature::LongNeck, _) => body::long_neck(),
        }
    }

    /// The five poses.
    pub fn poses(self) -> Vec<pose::Pose> {
        match self {
            Creature::Biped => pose::biped_poses(),
            Creature::Quadruped => pose::four_legged_poses(3),
            Creature::LongNeck => pose::four_legged_poses(5),
        }
    }
}

impl fmt::Display for Creature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Creature {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Creature::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                format!("unknown creature `{s}` (expected biped, quadruped or longneck)")
            })
    }
}

/// Versions of the creatures, and so of the default dataset made of them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Version {
    /// The first: a biped nearly symmetric front to back (its null
    /// reflected front to back 1.35 mean edges from itself at 3,000
    /// vertices), so every intrinsic method could exchange its front and
    /// back.
    V1,
    /// The biped with a front ([`body::biped_with_front`]); the quadruped
    /// and the long neck as in version 1.
    #[default]
    V2,
    /// The quadruped with a head ([`body::quadruped_with_head`]); the biped
    /// as in version 2, the long neck as in version 1. Not yet the default
    /// (docs/results.md says why).
    V3,
}

impl Version {
    /// Every version, oldest first.
    pub const ALL: [Version; 3] = [Version::V1, Version::V2, Version::V3];

    /// The version's number.
    pub fn number(self) -> u32 {
        match self {
            Version::V1 => 1,
            Version::V2 => 2,
            Version::V3 => 3,
        }
    }
}

impl fmt::Display for Version {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.number())
    }
}

impl FromStr for Version {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Version::ALL
            .into_iter()
            .find(|v| v.number().to_string() == s)
            .ok_or_else(|| format!("unknown creatures version `{s}` (expected 1, 2 or 3)"))
    }
}

/// Build parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreatureParams {
    /// Target vertex count (2,000 to 60,000); the build takes the nearest
    /// count its subdivision scheme reaches.
    pub vertices: usize,
    /// Seed of the variations: body proportions within 3% per axis and each
    /// pose angle within 15%.
    pub seed: u64,
    /// Version of the bodies (default the latest).
    pub version: Version,
}

impl Default for CreatureParams {
    fn default() -> Self {
        Self {
            vertices: 6000,
            seed: 2010,
            version: Version::default(),
        }
    }
}

/// Range of target vertex counts.
pub const VERTEX_RANGE: std::ops::RangeInclusive<usize> = 2000..=60000;

impl CreatureParams {
    /// Check the parameters.
    pub fn validate(&self) -> Result<(), MeshError> {
        if !VERTEX_RANGE.contains(&self.vertices) {
            return Err(MeshError::InvalidParameter {
                name: "vertices",
                reason: format!(
                    "must lie in {}..={}, got {}",
                    VERTEX_RANGE.start(),
                    VERTEX_RANGE.end(),
                    self.vertices
                ),
            });
        }
        Ok(())
    }
}

/// A built creature.
#[derive(Clone, Debug)]
pub struct Built {
    /// Its name (a creature's, or a zoo member's: [`zoo::Plan::name`]).
    pub name: String,
    /// The null shape.
    pub null: TriMesh,
    /// The five poses, on the null's triangulation.
    pub poses: Vec<TriMesh>,
    /// Their names.
    pub pose_names: Vec<&'static str>,
    /// Catmull-Clark levels and bilinear split of the scheme used.
    pub scheme: (usize, usize),
}

/// SplitMix64: a small, fixed generator for the seed's variations, so that
/// the creatures do not change with a random-number crate's version.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `1 - r .. 1 + r`.
    fn around_one(&mut self, r: f64) -> f64 {
        1.0 + r * (2.0 * self.next() - 1.0)
    }
}

/// The scheme (Catmull-Clark levels, bilinear split) whose vertex count is
/// nearest to `target` (in ratio) for a cage of `quads` quads.
pub fn choose_scheme(quads: usize, target: usize) -> (usize, usize) {
    let mut best = (1, 1);
    let mut best_err = f64::INFINITY;
    for levels in 1..=5 {
        for split in 1..=8 {
            let v = subdivide::Scheme::count(quads, levels, split) as f64;
            let err = (v / target as f64).ln().abs();
            if err < best_err - 1e-12 {
                best_err = err;
                best = (levels, split);
            }
        }
    }
    best
}

/// Make positions exactly mirror-symmetric under `x -> -x`: each vertex is
/// paired with the vertex nearest to its mirror image, and each pair (or fixed
/// point) is replaced by the symmetric average. Fails if the pairing is not an
/// involution (the positions were not nearly symmetric).
fn symmetrize(pos: &mut [Vec3], tolerance: f64) -> Result<(), MeshError> {
    let tree = NearestNeighbors::from_points3(pos);
    let m: Vec<u32> = pos
        .iter()
        .map(|p| {
            tree.nearest(&[-p[0], p[1], p[2]])
                .map_or(u32::MAX, |(v, _)| v)
        })
        .collect();
    for (v, &w) in m.iter().enumerate() {
        let w = w as usize;
        let off = geometry::dist(cage::mirror(pos[v]), pos[w]);
        if m[w] as usize != v || off > tolerance {
            return Err(MeshError::NoMirrorTwin {
                vertex: v,
                nearest: w,
                gap: off,
            });
        }
    }
    for v in 0..pos.len() {
        let w = m[v] as usize;
        if w == v {
            pos[v][0] = 0.0;
        } else if v < w {
            let a = pos[v];
            let b = cage::mirror(pos[w]);
            let s = geometry::scale(geometry::add(a, b), 0.5);
            pos[v] = s;
            pos[w] = cage::mirror(s);
        }
    }
    Ok(())
}

/// Build `creature` and its poses.
pub fn build(creature: Creature, params: &CreatureParams) -> Result<Built, MeshError> {
    params.validate()?;
    let rng = SplitMix(params.seed ^ (creature as u64).wrapping_mul(0xA24B_AED4_963E_E407));
    build_body(
        creature.name().to_string(),
        creature.body(params.version),
        &creature.poses(),
        creature.size(),
        rng,
        params,
    )
}

/// `body` stretched by the seed's variations, subdivided to
/// `params.vertices`, made exactly symmetric and scaled to `size`, and
/// posed in each of `poses` (each angle varied by the seed).
fn build_body(
    name: String,
    mut body: body::Body,
    poses: &[pose::Pose],
    size: f64,
    mut rng: SplitMix,
    params: &CreatureParams,
) -> Result<Built, MeshError> {
    let stretch = [
        rng.around_one(0.03),
        rng.around_one(0.03),
        rng.around_one(0.03),
    ];
    for p in body.cage.pos.iter_mut() {
        for k in 0..3 {
            p[k] *= stretch[k];
        }
    }
    let (levels, split) = choose_scheme(body.cage.quads.len(), params.vertices);
    let scheme = subdivide::Scheme::new(body.cage.pos.len(), &body.cage.quads, levels, split);
    let mut pos = scheme.apply(&body.cage.pos);
    let h = {
        let q = &scheme.quads[0];
        geometry::dist(pos[q[0] as usize], pos[q[1] as usize])
    };
    symmetrize(&mut pos, 1e-6 * h.max(1e-300))?;
    let faces = subdivide::triangulate(&scheme.quads, &pos);
    let null = TriMesh::new(pos, faces.clone())?;
    let factor = size / null.area().sqrt();
    let scale =
        |p: Vec<Vec3>| -> Vec<Vec3> { p.into_iter().map(|q| geometry::scale(q, factor)).collect() };
    let null = null.with_positions(scale(null.positions().to_vec()))?;
    let mut posed = Vec::new();
    let mut pose_names = Vec::new();
    for pose in poses {
        let amplitude: Vec<f64> = pose.turns.iter().map(|_| rng.around_one(0.15)).collect();
        let cage_pos =
            pose::posed(&body, pose, &amplitude).map_err(|reason| MeshError::InvalidParameter {
                name: "pose",
                reason,
            })?;
        let p = scale(scheme.apply(&cage_pos));
        posed.push(TriMesh::new(p, faces.clone())?);
        pose_names.push(pose.name);
    }
    Ok(Built {
        name,
        null,
        poses: posed,
        pose_names,
        scheme: (levels, split),
    })
}

/// A creature's null and a copy of it with its vertices renumbered at random:
/// what the method crates' self-matching tests match.
#[derive(Clone, Debug)]
pub struct PermutedCopy {
    /// The null.
    pub x: TriMesh,
    /// The renumbered copy: its vertex `i` is vertex `order[i]` of `x`.
    pub y: TriMesh,
    /// See `y`.
    pub order: Vec<u32>,
    /// The null's mirror map (`sym[v]` the vertex mirror to `v`; the creatures
    /// are exactly symmetric in x).
    pub sym: Vec<u32>,
}

/// `creature` built with `params`, renumbered by
/// [`mesh_core::shapes::permutation`] with `permutation_seed`.
pub fn permuted_copy(
    creature: Creature,
    params: &CreatureParams,
    permutation_seed: u64,
) -> Result<PermutedCopy, MeshError> {
    let x = build(creature, params)?.null;
    let order = mesh_core::shapes::permutation(x.n_vertices(), permutation_seed);
    let y = x.permuted(&order)?;
    let sym = mesh_core::symmetry::mirror_map(&x, Some(mesh_core::symmetry::Axis::X), 0.0)?.map;
    Ok(PermutedCopy { x, y, order, sym })
}
