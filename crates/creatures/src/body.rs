//! The three body plans: a biped, a quadruped and a long-necked quadruped, as
//! box-model cages (torso grid plus extruded chains), with their joints.
//!
//! Units are arbitrary; [`crate::build`] scales each creature to its size. The
//! right-hand chains (x > 0) are stated once and mirrored, so the cage is
//! mirror-symmetric under x -> -x by construction.

use crate::cage::{Cage, Side, Step, mirror};
use mesh_core::geometry::Vec3;

/// A creature's cage and the names of its chains (index = chain id).
#[derive(Clone, Debug)]
pub struct Body {
    /// The cage.
    pub cage: Cage,
    /// Chain names (`leg.r`, `leg.l`, ...).
    pub chains: Vec<&'static str>,
}

impl Body {
    /// The id of a chain.
    pub fn chain(&self, name: &str) -> Option<u16> {
        self.chains
            .iter()
            .position(|c| *c == name)
            .map(|i| i as u16)
    }
}

/// The block of faces mirroring `(side, u, v)` on a torso of `n` cells.
fn mirror_block(
    side: Side,
    u: std::ops::Range<usize>,
    v: std::ops::Range<usize>,
    n: [usize; 3],
) -> (Side, std::ops::Range<usize>, std::ops::Range<usize>) {
    let flip = |r: std::ops::Range<usize>| (n[0] - r.end)..(n[0] - r.start);
    match side {
        // XMax runs (y, z); XMin runs (z, y).
        Side::XMax => (Side::XMin, v, u),
        Side::XMin => (Side::XMax, v, u),
        // x is the first free axis of YMin and ZMax, the second of YMax and ZMin.
        Side::YMin | Side::ZMax => (side, flip(u), v),
        Side::YMax | Side::ZMin => (side, u, flip(v)),
    }
}

pub(crate) struct Builder {
    cage: Cage,
    chains: Vec<&'static str>,
    n: [usize; 3],
}

impl Builder {
    pub(crate) fn new(lo: Vec3, hi: Vec3, n: [usize; 3], shape: impl Fn(Vec3) -> Vec3) -> Self {
        Self {
            cage: Cage::torso(lo, hi, n, shape),
            chains: Vec::new(),
            n,
        }
    }

    /// A chain on the symmetry plane (its block and steps must be symmetric).
    pub(crate) fn centre(
        &mut self,
        name: &'static str,
        side: Side,
        u: std::ops::Range<usize>,
        v: std::ops::Range<usize>,
        steps: &[Step],
    ) {
        let region = self.cage.block(side, u, v);
        let id = self.chains.len() as u16;
        self.chains.push(name);
        self.cage.extrude(&region, id, steps);
    }

    /// A right-hand chain and its mirror image (`name.r`, `name.l`).
    pub(crate) fn pair(
        &mut self,
        names: [&'static str; 2],
        side: Side,
        u: std::ops::Range<usize>,
        v: std::ops::Range<usize>,
        steps: &[Step],
    ) {
        let (ms, mu, mv) = mirror_block(side, u.clone(), v.clone(), self.n);
        let region = self.cage.block(side, u, v);
        let id = self.chains.len() as u16;
        self.chains.push(names[0]);
        self.cage.extrude(&region, id, steps);
        let mirrored: Vec<Step> = steps
            .iter()
            .map(|s| Step::new(mirror(s.dir), s.len, s.scale))
            .collect();
        let region = self.cage.block(ms, mu, mv);
        self.chains.push(names[1]);
        self.cage.extrude(&region, id + 1, &mirrored);
    }

    pub(crate) fn done(self) -> Body {
        Body {
            cage: self.cage,
            chains: self.chains,
        }
    }
}

/// A rounded box: each point of the box `[lo, hi]` moved `amount` of the way
/// to its image under the cube-to-ball map (which sends the box onto its
/// inscribed ellipsoid and keeps the grid's symmetry).
pub(crate) fn rounded(lo: Vec3, hi: Vec3, amount: f64) -> impl Fn(Vec3) -> Vec3 {
    move |p: Vec3| {
        let c: Vec3 = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let h: Vec3 = std::array::from_fn(|k| 0.5 * (hi[k] - lo[k]));
        let [u, v, w]: [f64; 3] = std::array::from_fn(|k| (p[k] - c[k]) / h[k]);
        let (u2, v2, w2) = (u * u, v * v, w * w);
        let ball = [
            u * (1.0 - v2 / 2.0 - w2 / 2.0 + v2 * w2 / 3.0).max(0.0).sqrt(),
            v * (1.0 - u2 / 2.0 - w2 / 2.0 + u2 * w2 / 3.0).max(0.0).sqrt(),
            w * (1.0 - u2 / 2.0 - v2 / 2.0 + u2 * v2 / 3.0).max(0.0).sqrt(),
        ];
        let cube = [u, v, w];
        std::array::from_fn(|k| c[k] + h[k] * (cube[k] + amount * (ball[k] - cube[k])))
    }
}

pub(crate) fn steps(dir: Vec3, len: f64, scales: &[f64]) -> Vec<Step> {
    scales.iter().map(|&s| Step::new(dir, len, s)).collect()
}

/// Height on a biped's torso (y from 90 to 150): 0 at the hips, 1 at the
/// shoulders.
fn torso_height(p: Vec3) -> f64 {
    (p[1] - 90.0) / 60.0
}

/// A biped's width across its torso at height `t`: hips 1, waist 0.85,
/// chest 1, shoulders 1.05.
fn waist_width(t: f64) -> f64 {
    1.0 - 0.15 * (1.0 - (2.0 * (t - 0.35)).powi(2)).max(0.0) + 0.05 * t.powi(4)
}

/// A humanoid standing with arms held a little away from the body. Chains:
/// `leg.r/l` (hip ring 0, knee ring 4, ankle ring 8), `arm.r/l` (shoulder ring
/// 1, elbow ring 4, wrist ring 7), `head` (neck ring 1).
pub fn biped() -> Body {
    let (lo, hi) = ([-16.0, 90.0, -10.0], [16.0, 150.0, 10.0]);
    let round = rounded(lo, hi, 0.5);
    let waist = move |p: Vec3| {
        let p = round(p);
        let f = waist_width(torso_height(p));
        [p[0] * f, p[1], p[2] * (0.9 + 0.1 * f)]
    };
    let mut b = Builder::new(lo, hi, [4, 6, 2], waist);
    let mut leg = steps([0.08, -1.0, 0.0], 11.0, &[0.85, 0.97, 0.95, 0.92]);
    leg.extend(steps([0.03, -1.0, 0.0], 11.0, &[0.95, 0.95, 0.9, 0.85]));
    leg.push(Step::new([0.0, -0.6, 1.0], 6.0, 0.95));
    leg.extend(steps([0.0, -0.1, 1.0], 9.0, &[0.8, 0.7]));
    b.pair(["leg.r", "leg.l"], Side::YMin, 2..4, 0..2, &leg);
    let mut arm = vec![Step::new([1.0, -0.2, 0.0], 7.0, 0.6)];
    arm.extend(steps([0.35, -1.0, 0.0], 10.0, &[0.95, 0.97, 0.95]));
    arm.extend(steps([0.3, -1.0, 0.0], 9.0, &[0.92, 0.95, 0.9]));
    arm.extend(steps([0.25, -1.0, 0.0], 7.0, &[1.05, 0.8, 0.55]));
    b.pair(["arm.r", "arm.l"], Side::XMax, 4..6, 0..2, &arm);
    let up = [0.0, 1.0, 0.0];
    let head = [
        Step::new(up, 5.0, 0.6),
        Step::new(up, 5.0, 1.0),
        Step::new(up, 6.0, 1.6),
        Step::new(up, 9.0, 1.05),
        Step::new(up, 9.0, 0.95),
        Step::new(up, 5.0, 0.6),
    ];
    b.centre("head", Side::YMax, 0..2, 1..3, &head);
    b.done()
}

/// The humanoid with a front (the default dataset from version 2): the
/// chest and belly rounder than the back, the buttocks behind, the upper
/// body, neck and head carried forward of the hips, the upper arms hanging
/// close to the body and the forearms held forward from the elbows (as if
/// reaching for something), longer feet. Reflected front to back, its null
/// lies far from itself (as a human's does; [`biped`] is nearly symmetric
/// front to back), and each elbow comes within a few edges of its own waist,
/// which is where the topology class welds. The same chains and joint rings
/// as [`biped`].
pub fn biped_with_front() -> Body {
    let (lo, hi) = ([-16.0, 90.0, -10.0], [16.0, 150.0, 10.0]);
    let round = rounded(lo, hi, 0.5);
    let torso = move |p: Vec3| {
        let p = round(p);
        let t = torso_height(p);
        let f = waist_width(t);
        let bump = |c: f64, w: f64| (-((t - c) / w).powi(2)).exp();
        // Front (z > 0): chest and belly; back: flatter, buttocks low.
        let z = if p[2] > 0.0 {
            p[2] * (1.0 + 0.7 * bump(0.72, 0.16))
        } else {
            p[2] * (0.7 + 0.6 * bump(0.0, 0.14))
        };
        // The upper body carried forward of the hips.
        [p[0] * f, p[1], z * (0.9 + 0.1 * f) + 12.0 * t * t]
    };
    let mut b = Builder::new(lo, hi, [4, 6, 2], torso);
    let mut leg = steps([0.08, -1.0, 0.0], 11.0, &[0.85, 0.97, 0.95, 0.92]);
    leg.extend(steps([0.03, -1.0, 0.0], 11.0, &[0.95, 0.95, 0.9, 0.85]));
    leg.push(Step::new([0.0, -0.6, 1.0], 6.0, 0.95));
    leg.extend(steps([0.0, -0.1, 1.0], 11.0, &[0.85, 0.8, 0.65]));
    b.pair(["leg.r", "leg.l"], Side::YMin, 2..4, 0..2, &leg);
    let mut arm = vec![Step::new([1.0, -0.2, 0.0], 7.0, 0.6)];
    arm.extend(steps([-0.15, -1.0, 0.0], 10.0, &[0.95, 0.97, 0.95]));
    arm.extend(steps([0.1, -0.25, 1.0], 11.0, &[0.92, 0.95, 0.9]));
    arm.extend(steps([0.05, -0.15, 1.0], 11.0, &[1.05, 0.8, 0.55]));
    b.pair(["arm.r", "arm.l"], Side::XMax, 4..6, 0..2, &arm);
    let head = [
        Step::new([0.0, 1.0, 0.9], 5.0, 0.6),
        Step::new([0.0, 1.0, 0.9], 5.0, 1.0),
        Step::new([0.0, 1.0, 0.6], 6.0, 1.6),
        Step::new([0.0, 1.0, 0.3], 9.0, 1.05),
        Step::new([0.0, 1.0, 0.0], 9.0, 0.95),
        Step::new([0.0, 1.0, -0.2], 5.0, 0.6),
    ];
    b.centre("head", Side::YMax, 0..2, 1..3, &head);
    b.done()
}

/// Proportions of a four-legged body.
struct Quad {
    half_width: f64,
    height: [f64; 2],
    half_length: f64,
    cells: [usize; 3],
    leg_cells: [std::ops::Range<usize>; 2],
    leg: Vec<Step>,
    hind_leg: Vec<Step>,
    neck_rows: std::ops::Range<usize>,
    neck: Vec<Step>,
    tail: Vec<Step>,
}

fn four_legged(q: Quad) -> Body {
    four_legged_shaped(q, |p| p)
}

/// A four-legged body whose rounded torso is then reshaped by `shape`.
fn four_legged_shaped(q: Quad, shape: impl Fn(Vec3) -> Vec3) -> Body {
    let lo = [-q.half_width, q.height[0], -q.half_length];
    let hi = [q.half_width, q.height[1], q.half_length];
    let round = rounded(lo, hi, 0.75);
    let mut b = Builder::new(lo, hi, q.cells, move |p| shape(round(p)));
    let nx = q.cells[0];
    let [hind, front] = q.leg_cells;
    b.pair(
        ["front.r", "front.l"],
        Side::YMin,
        nx / 2..nx,
        front,
        &q.leg,
    );
    b.pair(
        ["hind.r", "hind.l"],
        Side::YMin,
        nx / 2..nx,
        hind,
        &q.hind_leg,
    );
    let mid = nx / 2 - 1..nx / 2 + 1;
    b.centre("neck", Side::ZMax, mid.clone(), q.neck_rows, &q.neck);
    let ny = q.cells[1];
    b.centre("tail", Side::ZMin, ny - 2..ny, mid, &q.tail);
    b.done()
}

/// A dog-like quadruped. Chains: `front.r/l`, `hind.r/l` (shoulder or hip ring
/// 0, elbow or knee ring 3, wrist ring 6), `neck` (ring 0 at the shoulders),
/// `tail` (ring 0).
pub fn quadruped() -> Body {
    let mut leg = steps([0.05, -1.0, 0.0], 5.0, &[0.85, 0.95, 0.95]);
    leg.extend(steps([0.0, -1.0, 0.0], 5.0, &[0.95, 0.95, 0.9]));
    leg.push(Step::new([0.0, -0.6, 1.0], 4.0, 1.0));
    leg.extend(steps([0.0, 0.0, 1.0], 4.0, &[0.8, 0.6]));
    let neck = vec![
        Step::new([0.0, 0.8, 1.0], 5.0, 0.9),
        Step::new([0.0, 0.8, 1.0], 5.0, 0.9),
        Step::new([0.0, 0.2, 1.0], 5.0, 1.3),
        Step::new([0.0, 0.0, 1.0], 6.0, 1.0),
        Step::new([0.0, -0.2, 1.0], 5.0, 0.7),
        Step::new([0.0, -0.2, 1.0], 5.0, 0.8),
        Step::new([0.0, -0.2, 1.0], 3.0, 0.6),
    ];
    let mut tail = vec![Step::new([0.0, 0.6, -1.0], 5.0, 0.7)];
    tail.extend(steps([0.0, 0.8, -1.0], 5.0, &[0.85, 0.85, 0.85, 0.85, 0.7]));
    four_legged(Quad {
        half_width: 10.0,
        height: [40.0, 60.0],
        half_length: 25.0,
        cells: [4, 4, 10],
        leg_cells: [1..3, 7..9],
        hind_leg: leg.clone(),
        leg,
        neck_rows: 2..4,
        neck,
        tail,
    })
}

/// A long-necked, long-legged quadruped (a horse to a giraffe). Chains as for
/// [`quadruped`], the knee at ring 5 and the wrist at ring 9.
pub fn long_neck() -> Body {
    let mut leg = steps([0.03, -1.0, 0.0], 6.0, &[0.85, 0.95, 0.95, 0.95, 0.95]);
    leg.extend(steps([0.0, -1.0, 0.0], 6.0, &[0.92, 0.95, 0.95, 0.95]));
    leg.push(Step::new([0.0, -1.0, 0.2], 5.0, 1.1));
    leg.push(Step::new([0.0, -1.0, 0.0], 3.0, 0.8));
    let mut neck = steps(
        [0.0, 1.6, 1.0],
        6.0,
        &[0.85, 0.95, 0.97, 0.97, 0.97, 0.97, 0.97, 0.97],
    );
    neck.push(Step::new([0.0, 0.4, 1.0], 6.0, 1.25));
    neck.extend(steps([0.0, -0.3, 1.0], 6.0, &[0.95, 0.8, 0.6]));
    let mut tail = vec![Step::new([0.0, 0.2, -1.0], 5.0, 0.6)];
    tail.extend(steps([0.0, -1.0, -0.6], 6.0, &[0.85, 0.85, 0.85, 0.8]));
    four_legged(Quad {
        half_width: 12.0,
        height: [80.0, 110.0],
        half_length: 36.0,
        cells: [4, 5, 12],
        leg_cells: [1..3, 9..11],
        hind_leg: leg.clone(),
        leg,
        neck_rows: 3..5,
        neck,
        tail,
    })
}

/// The dog with a head (version 3 of the creatures): [`quadruped`]
/// is nearly the same seen from either end (its neck and head as long and
/// as thin as its tail; reflected head to tail its null lies 1.30 mean
/// edges from itself at 3,000 vertices), so a method reading only the
/// shape's own geometry can exchange them. This one has a deep chest and a
/// tucked belly, a short thick neck under a broad head with a muzzle, hind
/// legs with thighs and hocks, and a short, thin tail. The same chains and
/// joint rings as [`quadruped`].
pub fn quadruped_with_head() -> Body {
    let mut leg = steps([0.05, -1.0, 0.0], 5.0, &[0.8, 0.95, 0.95]);
    leg.extend(steps([0.0, -1.0, 0.0], 5.0, &[0.9, 0.95, 0.9]));
    leg.push(Step::new([0.0, -0.6, 1.0], 4.0, 1.0));
    leg.extend(steps([0.0, 0.0, 1.0], 4.0, &[0.8, 0.6]));
    let mut hind_leg = vec![
        Step::new([0.05, -1.0, -0.3], 5.0, 1.0),
        Step::new([0.05, -1.0, -0.1], 5.0, 0.85),
        Step::new([0.0, -1.0, 0.4], 5.0, 0.8),
    ];
    hind_leg.extend(steps([0.0, -1.0, -0.25], 5.0, &[0.9, 0.9, 0.9]));
    hind_leg.push(Step::new([0.0, -0.6, 1.0], 4.0, 1.0));
    hind_leg.extend(steps([0.0, 0.0, 1.0], 4.0, &[0.8, 0.6]));
    let neck = vec![
        Step::new([0.0, 1.2, 1.0], 4.0, 1.0),
        Step::new([0.0, 1.2, 1.0], 4.0, 0.95),
        Step::new([0.0, 0.5, 1.0], 5.0, 1.45),
        Step::new([0.0, 0.0, 1.0], 6.0, 1.05),
        Step::new([0.0, -0.3, 1.0], 4.0, 0.65),
        Step::new([0.0, -0.3, 1.0], 5.0, 0.9),
        Step::new([0.0, -0.3, 1.0], 3.0, 0.6),
    ];
    let mut tail = vec![Step::new([0.0, 0.6, -1.0], 4.0, 0.45)];
    tail.extend(steps([0.0, 0.9, -1.0], 4.0, &[0.8, 0.8, 0.7]));
    let (half_length, height) = (25.0, [40.0, 60.0]);
    // Deep at the chest, tucked at the belly behind it (z: tail -25 to
    // head +25; y: belly 40 to back 60).
    let torso = move |p: Vec3| {
        let t = (p[2] + half_length) / (2.0 * half_length);
        let bump = |c: f64, w: f64| (-((t - c) / w).powi(2)).exp();
        let chest = bump(0.72, 0.2);
        let below = (height[0] + height[1]) / 2.0 - p[1];
        let depth = 1.0 + 0.45 * chest - 0.2 * bump(0.4, 0.15);
        let y = if below > 0.0 {
            p[1] - below * (depth - 1.0)
        } else {
            p[1]
        };
        [p[0] * (1.0 + 0.15 * chest), y, p[2]]
    };
    four_legged_shaped(
        Quad {
            half_width: 10.0,
            height,
            half_length,
            cells: [4, 4, 10],
            leg_cells: [1..3, 7..9],
            leg,
            hind_leg,
            neck_rows: 2..4,
            neck,
            tail,
        },
        torso,
    )
}
