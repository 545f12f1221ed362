//! The colours of the pictures: the null coloured by its position, the
//! target coloured through a map (colour transfer), and each point's error
//! on a fixed scale.
//!
//! The position colouring is affine in the position (each channel a
//! coordinate, scaled into the null's bounding box), so the colour of a
//! point inside a triangle is the barycentric mix of its corners' colours,
//! and a map to a face point transfers exactly the colour of that point.

use crate::render::Ball;
use mesh_core::geometry::Vec3;
use mesh_core::{Correspondence, Density, SurfacePoint, TriMesh};

/// A colour, each channel in `[0, 1]`.
pub type Rgb = [f32; 3];

/// The colour of points the map says nothing of.
pub const UNMAPPED: Rgb = [0.82, 0.82, 0.82];

/// The colour of points whose error the measure did not read.
pub const UNREAD: Rgb = [0.55, 0.55, 0.6];

/// Each channel a coordinate of the null, scaled from its bounding box into
/// `[LOW, LOW + SPAN]` (no channel black or saturated, so that shading
/// stays visible).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionColouring {
    lo: Vec3,
    inv_extent: Vec3,
}

const LOW: f64 = 0.12;
const SPAN: f64 = 0.8;

impl PositionColouring {
    /// The colouring of `null`.
    pub fn of(null: &TriMesh) -> Self {
        let (lo, hi) = null.bounding_box();
        let inv_extent = [0, 1, 2].map(|k| {
            let e = hi[k] - lo[k];
            if e > 0.0 && e.is_finite() {
                1.0 / e
            } else {
                0.0
            }
        });
        Self { lo, inv_extent }
    }

    /// The colour at position `p`.
    pub fn at(&self, p: Vec3) -> Rgb {
        [0, 1, 2].map(|k| (LOW + SPAN * ((p[k] - self.lo[k]) * self.inv_extent[k])) as f32)
    }

    /// The colour of every vertex of `mesh` (the null's own picture).
    pub fn vertices(&self, mesh: &TriMesh) -> Vec<Rgb> {
        mesh.positions().iter().map(|&p| self.at(p)).collect()
    }
}

/// What a map gives the target: a colour per vertex (a dense map) or balls
/// at the matched points (a sparse one; the surface keeps [`UNMAPPED`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Painting {
    /// One colour per vertex of the shape.
    pub vertices: Vec<Rgb>,
    /// Balls at points.
    pub balls: Vec<Ball>,
}

/// The target `y` coloured through the map `c` into `null`: each point of
/// `y` takes the colour of its image on `null`.
pub fn transfer(
    colouring: &PositionColouring,
    null: &TriMesh,
    y: &TriMesh,
    c: &Correspondence,
) -> Painting {
    per_point(y, c, |k| colouring.at(c.pairs[k].1.position(null)))
}

/// The matched points on `null` itself, for a sparse map (balls in their own
/// colour on an unmapped surface); a dense map's null is coloured whole.
pub fn null_painting(
    colouring: &PositionColouring,
    null: &TriMesh,
    c: &Correspondence,
) -> Painting {
    match c.density {
        Density::Dense => Painting {
            vertices: colouring.vertices(null),
            balls: vec![],
        },
        Density::Sparse => Painting {
            vertices: vec![UNMAPPED; null.n_vertices()],
            balls: c
                .pairs
                .iter()
                .map(|(_, x)| {
                    let centre = x.position(null);
                    Ball {
                        centre,
                        colour: colouring.at(centre),
                    }
                })
                .collect(),
        },
    }
}

/// The target `y` coloured by each point's error (`errors[k]` of the map's
/// `k`-th pair) on `scale`.
pub fn error_painting(
    scale: &ErrorScale,
    y: &TriMesh,
    c: &Correspondence,
    errors: &[f32],
) -> Painting {
    per_point(y, c, |k| {
        scale.colour(errors.get(k).copied().unwrap_or(f32::NAN))
    })
}

/// Colour `y` point by point: a dense map's vertices, or balls at a sparse
/// map's points of `y`.
fn per_point(y: &TriMesh, c: &Correspondence, colour: impl Fn(usize) -> Rgb) -> Painting {
    let mut vertices = vec![UNMAPPED; y.n_vertices()];
    let mut balls = Vec::new();
    for (k, (p, _)) in c.pairs.iter().enumerate() {
        match (c.density, p) {
            (Density::Dense, SurfacePoint::Vertex(v)) => {
                if let Some(slot) = vertices.get_mut(v.idx()) {
                    *slot = colour(k);
                }
            }
            _ => balls.push(Ball {
                centre: p.position(y),
                colour: colour(k),
            }),
        }
    }
    Painting { vertices, balls }
}

/// The error colour scale: the geodesic error over `sqrt(area of X)` (the
/// unit of the cumulative curves), from 0 to [`ErrorScale::TOP`] and above,
/// through light yellow (0), orange (0.05), red (0.1), crimson (0.15) to dark
/// purple (0.25 and above); grey where the error was not read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorScale {
    unit: f64,
}

/// The scale's stops: (normalized error, colour).
const STOPS: [(f64, Rgb); 5] = [
    (0.0, [1.0, 0.97, 0.72]),
    (0.05, [0.99, 0.64, 0.26]),
    (0.1, [0.9, 0.25, 0.12]),
    (0.15, [0.68, 0.06, 0.22]),
    (0.25, [0.3, 0.02, 0.32]),
];

impl ErrorScale {
    /// The normalized error the scale saturates at.
    pub const TOP: f64 = 0.25;

    /// The scale of a null of surface `area`.
    pub fn new(area: f64) -> Self {
        Self {
            unit: area.sqrt().max(1e-300),
        }
    }

    /// The colour of error `e` (in the mesh's units).
    pub fn colour(&self, e: f32) -> Rgb {
        if e.is_nan() {
            return UNREAD;
        }
        normalized_colour(f64::from(e) / self.unit)
    }
}

/// The colour of the normalized error `t`.
pub fn normalized_colour(t: f64) -> Rgb {
    let t = t.clamp(0.0, ErrorScale::TOP);
    for w in STOPS.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let f = ((t - t0) / (t1 - t0)) as f32;
            return [0, 1, 2].map(|k| c0[k] + f * (c1[k] - c0[k]));
        }
    }
    STOPS[STOPS.len() - 1].1
}

/// The stops of the scale, as (normalized error, colour), for its legend.
pub fn scale_stops() -> &'static [(f64, Rgb)] {
    &STOPS
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::VertexId;
    use mesh_core::shapes;

    #[test]
    fn a_face_point_takes_the_barycentric_mix_of_its_corners() {
        let mesh = shapes::icosphere(1, 1.0);
        let colouring = PositionColouring::of(&mesh);
        let f = mesh.faces()[7];
        let bary = [0.2, 0.3, 0.5];
        let p = SurfacePoint::Face {
            face: mesh_core::FaceId(7),
            bary,
        };
        let got = colouring.at(p.position(&mesh));
        for k in 0..3 {
            let mixed: f64 = (0..3)
                .map(|i| bary[i] * f64::from(colouring.at(mesh.position(VertexId(f[i])))[k]))
                .sum();
            assert!((f64::from(got[k]) - mixed).abs() < 1e-6);
        }
    }

    #[test]
    fn the_error_scale_is_monotone_in_darkness_and_saturates() {
        let lum = |c: Rgb| 0.3 * c[0] + 0.59 * c[1] + 0.11 * c[2];
        let mut last = f32::INFINITY;
        for i in 0..=30 {
            let l = lum(normalized_colour(i as f64 * 0.01));
            assert!(l <= last + 1e-6, "{i}");
            last = l;
        }
        assert_eq!(normalized_colour(0.25), normalized_colour(3.0));
        assert_eq!(ErrorScale::new(4.0).colour(f32::NAN), UNREAD);
        assert_eq!(ErrorScale::new(4.0).colour(0.1), normalized_colour(0.05));
    }
}
