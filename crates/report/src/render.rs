//! A small software renderer for pictures of shapes: an orthographic camera
//! fixed in the shapes' frame, a z-buffer, Lambert shading of per-vertex
//! colours, spheres for the points of sparse maps, several panels side by
//! side in one scale, written as PNG.

use crate::colour::Rgb;
use crate::error::{ReportError, Result};
use mesh_core::TriMesh;
use mesh_core::geometry::{self, Vec3};
pub use mesh_core::symmetry::Axis;
use std::path::Path;

/// The camera: the shape's up axis and front axis (with its sign) span the
/// picture's vertical and viewing directions, then the camera turns by `yaw`
/// about the up axis and looks down by `pitch` (radians). Every panel of a
/// picture, and every picture of one null, uses the same camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    up: Axis,
    front: Axis,
    front_sign: f64,
    yaw: f64,
    pitch: f64,
}

impl View {
    /// A three-quarter view of the front, from slightly above.
    pub fn new(up: Axis, front: Axis, front_sign: f64) -> Self {
        Self {
            up,
            front,
            front_sign: front_sign.signum(),
            yaw: 0.6,
            pitch: 0.25,
        }
    }

    /// The view of a mirror-symmetric shape (under `x -> -x`, as TOSCA's
    /// shapes and the default creatures are), `up` given or found: the axis,
    /// `y` or `z`, whose lowest point lies nearest the plane through the
    /// origin (both TOSCA's shapes, z up, and the creatures, y up, stand on
    /// it). The front is the other of the two, looking at its positive side.
    pub fn of_null(null: &TriMesh, up: Option<Axis>) -> Self {
        let up = up.unwrap_or_else(|| {
            let (lo, hi) = null.bounding_box();
            let gap = |a: usize| lo[a].abs() / (hi[a] - lo[a]).max(1e-12);
            if gap(2) < gap(1) { Axis::Z } else { Axis::Y }
        });
        let front = match up {
            Axis::X | Axis::Y => Axis::Z,
            Axis::Z => Axis::Y,
        };
        // Right-handed camera: right = up x front.
        let sign = if up == Axis::Z { -1.0 } else { 1.0 };
        Self::new(up, front, sign)
    }

    /// `p` in camera coordinates: right, up, towards the viewer.
    fn apply(&self, p: Vec3) -> Vec3 {
        let up = p[self.up.index()];
        let forward = self.front_sign * p[self.front.index()];
        let right_axis = 3 - self.up.index() - self.front.index();
        // The right axis keeps a right-handed frame (right, up, forward).
        let mut e_up = [0.0; 3];
        e_up[self.up.index()] = 1.0;
        let mut e_fw = [0.0; 3];
        e_fw[self.front.index()] = self.front_sign;
        let handed = geometry::cross(e_up, e_fw)[right_axis];
        let right = handed * p[right_axis];
        let (sy, cy) = self.yaw.sin_cos();
        let x = cy * right + sy * forward;
        let z = -sy * right + cy * forward;
        let (sp, cp) = self.pitch.sin_cos();
        [x, cp * up - sp * z, sp * up + cp * z]
    }
}

/// A ball drawn at a point of a sparse map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    /// Its centre, in the mesh's coordinates.
    pub centre: Vec3,
    /// Its colour.
    pub colour: Rgb,
}

/// One shape of a picture: the mesh, a colour per vertex, and balls.
#[derive(Clone, Debug)]
pub struct Panel<'a> {
    /// The mesh.
    pub mesh: &'a TriMesh,
    /// One colour per vertex.
    pub colours: Vec<Rgb>,
    /// Balls at points of a sparse map.
    pub balls: Vec<Ball>,
    /// Their radius, in the mesh's units.
    pub ball_radius: f64,
}

/// An RGB picture.
#[derive(Clone, Debug, PartialEq)]
pub struct Picture {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Rows top to bottom, three bytes a pixel.
    pub rgb: Vec<u8>,
}

impl Picture {
    /// The picture as PNG bytes.
    pub fn to_png(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        let mut encoder = png::Encoder::new(&mut bytes, self.width as u32, self.height as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Balanced);
        // Writing into memory fails only on a bad header, which the sizes
        // here cannot give.
        if let Ok(mut w) = encoder.write_header() {
            let _ = w.write_image_data(&self.rgb);
        }
        bytes
    }

    /// Write the picture as PNG to `path` (atomically).
    pub fn save(&self, path: &Path) -> Result<()> {
        let png = self.to_png();
        mesh_core::io::write_output(path, |w| {
            use std::io::Write;
            w.write_all(&png)
        })
        .map_err(ReportError::from)
    }
}

/// Light direction in camera coordinates (from the upper left, in front).
const LIGHT: Vec3 = [-0.35, 0.55, 0.76];
const MARGIN: usize = 6;

/// Shade `colour` by the cosine `lambert` (two-sided, a little ambient).
fn shade(colour: Rgb, lambert: f64) -> [u8; 3] {
    let s = (0.3 + 0.7 * lambert.abs()) as f32;
    colour.map(|c| (c * s * 255.0).round().clamp(0.0, 255.0) as u8)
}

/// Render `panels` in a row, `height` pixels high, all in one scale so that
/// shapes compare.
pub fn render_row(panels: &[Panel<'_>], view: &View, height: usize) -> Picture {
    let height = height.max(2 * MARGIN + 2);
    let viewed: Vec<Vec<Vec3>> = panels
        .iter()
        .map(|p| p.mesh.positions().iter().map(|&q| view.apply(q)).collect())
        .collect();
    let boxes: Vec<(Vec3, Vec3)> = viewed.iter().map(|v| geometry::bounding_box(v)).collect();
    let extent = boxes
        .iter()
        .map(|(lo, hi)| (hi[1] - lo[1]).max(hi[0] - lo[0]))
        .filter(|e| e.is_finite())
        .fold(0.0f64, f64::max);
    let px = (height - 2 * MARGIN) as f64 / extent.max(1e-12);
    let widths: Vec<usize> = boxes
        .iter()
        .map(|(lo, hi)| {
            let w = (hi[0] - lo[0]) * px;
            (if w.is_finite() { w.ceil() as usize } else { 0 }) + 2 * MARGIN
        })
        .collect();
    let width = widths.iter().sum::<usize>().max(1);
    let mut canvas = Canvas {
        width,
        height,
        rgb: vec![255u8; width * height * 3],
        depth: vec![f64::NEG_INFINITY; width * height],
    };
    let light = geometry::scale(LIGHT, 1.0 / geometry::norm(LIGHT));
    let mut x0 = 0usize;
    for ((panel, v), (w, (lo, _))) in panels.iter().zip(&viewed).zip(widths.iter().zip(&boxes)) {
        let to_px = |p: Vec3| -> Vec3 {
            [
                (x0 + MARGIN) as f64 + (p[0] - lo[0]) * px,
                (height - MARGIN) as f64 - (p[1] - lo[1]) * px,
                p[2],
            ]
        };
        let grey = [0.8, 0.8, 0.8];
        for t in panel.mesh.faces() {
            let [a, b, c] = t.map(|i| v[i as usize]);
            let n = geometry::cross(geometry::sub(b, a), geometry::sub(c, a));
            let len = geometry::norm(n);
            if len <= 0.0 {
                continue;
            }
            let lambert = geometry::dot(n, light) / len;
            let colour = |i: u32| shade(*panel.colours.get(i as usize).unwrap_or(&grey), lambert);
            canvas.triangle(
                [to_px(a), to_px(b), to_px(c)],
                [colour(t[0]), colour(t[1]), colour(t[2])],
            );
        }
        let radius = panel.ball_radius * px;
        for ball in &panel.balls {
            canvas.ball(
                to_px(view.apply(ball.centre)),
                [radius, panel.ball_radius],
                ball.colour,
                light,
            );
        }
        x0 += w;
    }
    Picture {
        width,
        height,
        rgb: canvas.rgb,
    }
}

struct Canvas {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
    depth: Vec<f64>,
}

impl Canvas {
    fn put(&mut self, x: usize, y: usize, z: f64, colour: [u8; 3]) {
        let i = y * self.width + x;
        if z > self.depth[i] {
            self.depth[i] = z;
            self.rgb[3 * i..3 * i + 3].copy_from_slice(&colour);
        }
    }

    /// Fill a triangle given in pixels (x, y, depth), its corners' colours
    /// interpolated.
    fn triangle(&mut self, p: [Vec3; 3], colours: [[u8; 3]; 3]) {
        let area =
            (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
        if area.abs() < 1e-12 || !area.is_finite() {
            return;
        }
        let lo_x = p.iter().map(|q| q[0]).fold(f64::INFINITY, f64::min);
        let hi_x = p.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max);
        let lo_y = p.iter().map(|q| q[1]).fold(f64::INFINITY, f64::min);
        let hi_y = p.iter().map(|q| q[1]).fold(f64::NEG_INFINITY, f64::max);
        let xmin = lo_x.floor().max(0.0) as usize;
        let xmax = (hi_x.ceil().max(0.0) as usize).min(self.width - 1);
        let ymin = lo_y.floor().max(0.0) as usize;
        let ymax = (hi_y.ceil().max(0.0) as usize).min(self.height - 1);
        for y in ymin..=ymax {
            for x in xmin..=xmax {
                let (qx, qy) = (x as f64 + 0.5, y as f64 + 0.5);
                let edge = |a: Vec3, b: Vec3| (b[0] - qx) * (a[1] - qy) - (b[1] - qy) * (a[0] - qx);
                let w0 = edge(p[2], p[1]) / area;
                let w1 = edge(p[0], p[2]) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let z = w0 * p[0][2] + w1 * p[1][2] + w2 * p[2][2];
                let mix = |k: usize| {
                    (w0 * f64::from(colours[0][k])
                        + w1 * f64::from(colours[1][k])
                        + w2 * f64::from(colours[2][k]))
                    .round() as u8
                };
                self.put(x, y, z, [mix(0), mix(1), mix(2)]);
            }
        }
    }

    /// A shaded ball centred at `c` (pixels and depth), its radius in pixels
    /// and in depth units.
    fn ball(&mut self, c: Vec3, [radius, depth_radius]: [f64; 2], colour: Rgb, light: Vec3) {
        let r = radius.max(1.5);
        let xmin = (c[0] - r).floor().max(0.0) as usize;
        let xmax = ((c[0] + r).ceil().max(0.0) as usize).min(self.width - 1);
        let ymin = (c[1] - r).floor().max(0.0) as usize;
        let ymax = ((c[1] + r).ceil().max(0.0) as usize).min(self.height - 1);
        for y in ymin..=ymax {
            for x in xmin..=xmax {
                let dx = (x as f64 + 0.5 - c[0]) / r;
                let dy = (c[1] - (y as f64 + 0.5)) / r;
                let rr = dx * dx + dy * dy;
                if rr > 1.0 {
                    continue;
                }
                let dz = (1.0 - rr).sqrt();
                let lambert = geometry::dot([dx, dy, dz], light);
                self.put(
                    x,
                    y,
                    c[2] + dz * depth_radius,
                    shade(colour, lambert.max(0.0)),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;

    #[test]
    fn a_uniformly_coloured_shape_shows_only_that_hue_on_white() {
        let mesh = shapes::icosphere(2, 1.0);
        let panel = Panel {
            mesh: &mesh,
            colours: vec![[1.0, 0.0, 0.0]; mesh.n_vertices()],
            balls: vec![],
            ball_radius: 0.0,
        };
        let pic = render_row(&[panel], &View::new(Axis::Y, Axis::Z, 1.0), 64);
        assert_eq!(pic.rgb.len(), pic.width * pic.height * 3);
        let mut red = 0;
        for px in pic.rgb.chunks(3) {
            if px != [255, 255, 255] {
                assert_eq!((px[1], px[2]), (0, 0), "{px:?}");
                red += 1;
            }
        }
        // A disc of diameter 52 pixels covers about 2100 of them.
        assert!((1900..2300).contains(&red), "{red}");
    }

    #[test]
    fn the_view_keeps_a_right_handed_frame() {
        for (up, front, sign) in [(Axis::Y, Axis::Z, 1.0), (Axis::Z, Axis::Y, -1.0)] {
            let v = View {
                up,
                front,
                front_sign: sign,
                yaw: 0.0,
                pitch: 0.0,
            };
            let (ex, ey, ez) = (
                v.apply([1.0, 0.0, 0.0]),
                v.apply([0.0, 1.0, 0.0]),
                v.apply([0.0, 0.0, 1.0]),
            );
            let det = geometry::dot(ex, geometry::cross(ey, ez));
            assert!((det - 1.0).abs() < 1e-12, "{det}");
        }
    }
}
