//! The validation zoo: creatures drawn from seeded body plans, for judging
//! methods on shapes they were not tuned on.
//!
//! The three default creatures are what the methods' parameters were chosen
//! on; the zoo is what they are judged on. Each member is drawn from a
//! [`Plan`]: a stance (upright on two legs, or horizontal on four or six),
//! the legs' length, number of segments and thickness, arms or none, a
//! tail or none, the neck's length and rise, the head's size, the torso's
//! proportions and the creature's overall size. Its five poses are drawn
//! too: each turns two to four joints (hips, shoulders, knees, elbows, the
//! neck's and the tail's bases) about seeded axes by seeded angles, so no
//! pose repeats a default creature's. Plans and poses follow from the seed
//! alone, by the crate's own generator, so a zoo is the same on every
//! machine; the builds are those of the default creatures (cage,
//! Catmull-Clark, exact mirror symmetry in `x`, poses on the null's
//! triangulation).

use crate::body::{Body, Builder, rounded, steps};
use crate::cage::{Side, Step};
use crate::pose::{Pose, Turn};
use crate::{Built, CreatureParams, SplitMix, build_body};
use mesh_core::MeshError;
use mesh_core::geometry::Vec3;

/// How many creatures `runner generate --zoo` makes by default.
pub const ZOO_SIZE: usize = 12;

/// The joint of an arm's elbow (see [`Plan::arm`]'s steps).
const ELBOW: u16 = 4;

/// How a zoo creature stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stance {
    /// Upright on one pair of legs (a biped, a kangaroo, a bird).
    Upright,
    /// A horizontal torso on two or three pairs of legs.
    Horizontal,
}

/// A zoo creature's body plan. Lengths are in the cage's units (the build
/// scales the creature to [`Plan::size`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The member's number in the zoo (0-based).
    pub index: usize,
    /// Upright or horizontal.
    pub stance: Stance,
    /// Pairs of legs: 1 when upright, 2 or 3 when horizontal.
    pub leg_pairs: usize,
    /// Whether it has a pair of arms (on a horizontal torso, at the front
    /// of its flanks, as a centaur's).
    pub arms: bool,
    /// The tail's segments (0: no tail).
    pub tail: usize,
    /// The neck's segments before the head.
    pub neck: usize,
    /// How steeply the neck rises (its segments' upward over forward slope).
    pub neck_rise: f64,
    /// The head's ring scale over the neck's (its bulk).
    pub head: f64,
    /// The torso's half width, height and half length (depth when upright).
    pub torso: Vec3,
    /// Each leg's segments (the knee after half of them).
    pub leg_segments: usize,
    /// Each leg segment's length.
    pub leg_segment: f64,
    /// The first leg ring's scale over the torso block it grows from (how
    /// thick the legs are).
    pub leg_thickness: f64,
    /// The square root of the built creature's surface area.
    pub size: f64,
}

/// The seed's generator for member `index`, used for its plan and then for
/// its build.
fn generator(seed: u64, index: usize) -> SplitMix {
    SplitMix(seed ^ (index as u64 + 1).wrapping_mul(0xD6E8_FEB8_6659_FD93))
}

impl SplitMix {
    /// Uniform in `lo..hi`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    /// An integer in `lo..=hi`.
    fn between(&mut self, lo: usize, hi: usize) -> usize {
        (lo + (self.next() * (hi - lo + 1) as f64) as usize).min(hi)
    }

    /// True with probability `p`.
    fn chance(&mut self, p: f64) -> bool {
        self.next() < p
    }

    /// `1.0` or `-1.0`, evenly.
    fn sign(&mut self) -> f64 {
        if self.chance(0.5) { 1.0 } else { -1.0 }
    }
}

impl Plan {
    /// Member `index` of the zoo of `seed`. The stances and leg counts cycle
    /// (upright, four legs, six legs, four legs with arms), so every twelve
    /// members hold three of each; everything else is drawn.
    pub fn new(seed: u64, index: usize) -> Self {
        let mut rng = generator(seed, index);
        let kind = index % 4;
        let stance = if kind == 0 {
            Stance::Upright
        } else {
            Stance::Horizontal
        };
        let leg_pairs = [1, 2, 3, 2][kind];
        let arms = match kind {
            0 => rng.chance(0.75),
            3 => true,
            _ => false,
        };
        let tail = if rng.chance(0.6) {
            rng.between(2, 6)
        } else {
            0
        };
        let neck = rng.between(1, if stance == Stance::Upright { 2 } else { 8 });
        let neck_rise = rng.uniform(0.2, 1.6);
        let head = rng.uniform(1.1, 1.6);
        let torso = match stance {
            Stance::Upright => [
                rng.uniform(12.0, 19.0),
                rng.uniform(48.0, 68.0),
                rng.uniform(8.0, 12.0),
            ],
            Stance::Horizontal => [
                rng.uniform(8.0, 13.0),
                rng.uniform(15.0, 26.0),
                rng.uniform(20.0, 30.0) + 6.0 * (leg_pairs - 2) as f64,
            ],
        };
        let (leg_segments, leg_segment) = match stance {
            Stance::Upright => (rng.between(6, 9), rng.uniform(8.0, 12.0)),
            Stance::Horizontal => (rng.between(5, 9), rng.uniform(4.0, 7.0)),
        };
        let leg_thickness = rng.uniform(0.6, 0.95);
        let size = rng.uniform(130.0, 190.0);
        Self {
            index,
            stance,
            leg_pairs,
            arms,
            tail,
            neck,
            neck_rise,
            head,
            torso,
            leg_segments,
            leg_segment,
            leg_thickness,
            size,
        }
    }

    /// A short name: `zoo03-hexapod`.
    pub fn name(&self) -> String {
        let kind = match (self.stance, self.leg_pairs, self.arms) {
            (Stance::Upright, _, true) => "biped",
            (Stance::Upright, _, false) => "armless-biped",
            (_, 3, _) => "hexapod",
            (_, _, true) => "centaur",
            _ => "quadruped",
        };
        format!("zoo{:02}-{kind}", self.index + 1)
    }

    /// The knee joint of a leg: the end of its first half.
    pub fn knee(&self) -> u16 {
        (self.leg_segments / 2) as u16
    }

    /// The joint where `limb` bends: an arm's elbow ([`ELBOW`]), else the
    /// leg's knee.
    fn bend(&self, limb: &str) -> u16 {
        if limb.starts_with("arm") {
            ELBOW
        } else {
            self.knee()
        }
    }

    /// One leg's steps from the torso down: the segments, tapering, the
    /// knee after half of them, then a foot turned forward.
    fn leg(&self) -> Vec<Step> {
        let mut leg = vec![Step::new(
            [0.05, -1.0, 0.0],
            self.leg_segment,
            self.leg_thickness,
        )];
        let rest: Vec<f64> = (1..self.leg_segments)
            .map(|i| {
                if i == self.leg_segments / 2 {
                    0.92
                } else {
                    0.96
                }
            })
            .collect();
        leg.extend(steps([0.02, -1.0, 0.0], self.leg_segment, &rest));
        let foot = (0.4 * self.leg_segment + 2.0).max(4.0);
        leg.push(Step::new([0.0, -0.6, 1.0], foot, 1.0));
        leg.push(Step::new([0.0, -0.1, 1.0], foot, 0.75));
        leg
    }

    /// The neck's steps and the head's: each along `forward` plus its rise
    /// times `up`.
    fn neck_and_head(&self, forward: Vec3, up: Vec3) -> Vec<Step> {
        let along =
            |f: f64, u: f64| -> Vec3 { std::array::from_fn(|k| f * forward[k] + u * up[k]) };
        let mut out: Vec<Step> = (0..self.neck)
            .map(|i| {
                Step::new(
                    along(1.0, self.neck_rise),
                    5.0,
                    if i == 0 { 0.8 } else { 0.95 },
                )
            })
            .collect();
        // The head swells over two steps, so its quads stay near square.
        let swell = self.head.sqrt();
        out.push(Step::new(along(1.0, 0.5), 4.0, swell));
        out.push(Step::new(along(1.0, 0.2), 4.0, swell));
        out.push(Step::new(along(1.0, 0.0), 5.0, 1.0));
        out.push(Step::new(along(1.0, -0.2), 5.0, 0.75));
        out.push(Step::new(along(1.0, -0.2), 3.0, 0.6));
        out
    }

    /// The tail's steps: out and down, tapering.
    fn tail(&self, out: Vec3, down: f64) -> Vec<Step> {
        let mut tail = vec![Step::new([out[0], out[1] + 0.4, out[2]], 5.0, 0.7)];
        let rest = vec![0.85; self.tail.saturating_sub(1)];
        tail.extend(steps([out[0], out[1] - down, out[2]], 5.0, &rest));
        tail
    }

    /// The arm's steps: out from the shoulder, down to the elbow (the end of
    /// the fourth step, [`ELBOW`]), forward.
    fn arm(&self) -> Vec<Step> {
        let mut arm = vec![Step::new([1.0, 0.2, 0.2], 6.0, 0.6)];
        arm.extend(steps([0.3, -1.0, 0.1], 9.0, &[0.95, 0.95, 0.92]));
        arm.extend(steps([0.1, -0.3, 1.0], 9.0, &[0.95, 0.9, 0.6]));
        arm
    }

    /// The plan's cage and chains.
    pub fn body(&self) -> Body {
        match self.stance {
            Stance::Upright => self.upright(),
            Stance::Horizontal => self.horizontal(),
        }
    }

    fn upright(&self) -> Body {
        let [w, h, d] = self.torso;
        let (lo, hi) = ([-w, 90.0, -d], [w, 90.0 + h, d]);
        let mut b = Builder::new(lo, hi, [4, 6, 2], rounded(lo, hi, 0.5));
        b.pair(["leg.r", "leg.l"], Side::YMin, 2..4, 0..2, &self.leg());
        if self.arms {
            b.pair(["arm.r", "arm.l"], Side::XMax, 4..6, 0..2, &self.arm());
        }
        // Up from the shoulders, leaning forward as the neck rises.
        let head = self.neck_and_head([0.0, 1.0, 0.0], [0.0, 0.0, 0.3]);
        b.centre("neck", Side::YMax, 0..2, 1..3, &head);
        if self.tail > 0 {
            b.centre(
                "tail",
                Side::ZMin,
                0..2,
                1..3,
                &self.tail([0.0, -0.3, -1.0], 0.5),
            );
        }
        b.done()
    }

    fn horizontal(&self) -> Body {
        let [w, h, l] = self.torso;
        let (lo, hi) = ([-w, 40.0, -l], [w, 40.0 + h, l]);
        let nz = if self.leg_pairs == 3 { 12 } else { 10 };
        let mut b = Builder::new(lo, hi, [4, 4, nz], rounded(lo, hi, 0.75));
        let leg = self.leg();
        let rows: &[(usize, [&'static str; 2])] = if self.leg_pairs == 3 {
            &[
                (1, ["hind.r", "hind.l"]),
                (5, ["mid.r", "mid.l"]),
                (9, ["front.r", "front.l"]),
            ]
        } else {
            &[(1, ["hind.r", "hind.l"]), (7, ["front.r", "front.l"])]
        };
        for &(z, names) in rows {
            b.pair(names, Side::YMin, 2..4, z..z + 2, &leg);
        }
        if self.arms {
            b.pair(
                ["arm.r", "arm.l"],
                Side::XMax,
                2..4,
                nz - 3..nz - 1,
                &self.arm(),
            );
        }
        let head = self.neck_and_head([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]);
        b.centre("neck", Side::ZMax, 1..3, 2..4, &head);
        if self.tail > 0 {
            b.centre(
                "tail",
                Side::ZMin,
                2..4,
                1..3,
                &self.tail([0.0, 0.2, -1.0], 0.8),
            );
        }
        b.done()
    }

    /// Five drawn poses of `body` (this plan's): each turns two to four
    /// joints. Limbs swing at the hip or shoulder about `x` (20-55 degrees)
    /// or spread about `z` (10-25), knees and elbows bend about `x` (20-60);
    /// the neck and the tail turn about `y` or nod about `x` (15-40).
    fn poses(&self, body: &Body, rng: &mut SplitMix) -> Vec<Pose> {
        const NAMES: [&str; 5] = ["pose 1", "pose 2", "pose 3", "pose 4", "pose 5"];
        NAMES
            .iter()
            .map(|&name| {
                let count = rng.between(2, 4);
                let mut turns: Vec<Turn> = Vec::new();
                while turns.len() < count {
                    let chain = body.chains[rng.between(0, body.chains.len() - 1)];
                    let limb = chain.contains('.');
                    let turn = if limb {
                        let at_knee = rng.chance(0.35);
                        let (ring, axis, degrees) = if at_knee {
                            (self.bend(chain), [1.0, 0.0, 0.0], rng.uniform(20.0, 60.0))
                        } else if rng.chance(0.75) {
                            (0, [1.0, 0.0, 0.0], rng.uniform(20.0, 55.0))
                        } else {
                            (0, [0.0, 0.0, 1.0], rng.uniform(10.0, 25.0))
                        };
                        Turn {
                            chain,
                            ring,
                            axis,
                            degrees: degrees * rng.sign(),
                        }
                    } else {
                        let axis = if rng.chance(0.5) {
                            [0.0, 1.0, 0.0]
                        } else {
                            [1.0, 0.0, 0.0]
                        };
                        Turn {
                            chain,
                            ring: 0,
                            axis,
                            degrees: rng.uniform(15.0, 40.0) * rng.sign(),
                        }
                    };
                    if !turns
                        .iter()
                        .any(|t| t.chain == turn.chain && t.ring == turn.ring)
                    {
                        turns.push(turn);
                    }
                }
                Pose { name, turns }
            })
            .collect()
    }
}

/// Member `index` of the zoo of `params.seed`, at `params.vertices`
/// (`params.version` concerns the default creatures only).
pub fn build(index: usize, params: &CreatureParams) -> Result<Built, MeshError> {
    params.validate()?;
    let plan = Plan::new(params.seed, index);
    let body = plan.body();
    let mut rng = generator(params.seed, index);
    // The plan drew its fields from the same generator, fewer than 64 draws:
    // the poses start after 64, so the plan's draws never reach into them.
    for _ in 0..64 {
        rng.next();
    }
    let poses = plan.poses(&body, &mut rng);
    build_body(plan.name(), body, &poses, plan.size, rng, params)
}
