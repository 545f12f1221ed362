//! The pictures of one map: the null coloured by position, the target
//! coloured through the map, the target coloured by each point's error;
//! all three under one camera and in one scale.

use crate::colour::{self, ErrorScale, Painting, PositionColouring};
use crate::render::{Panel, Picture, View, render_row};
use mesh_core::{Correspondence, TriMesh};

/// Height of a full-size picture, in pixels.
pub const FULL_HEIGHT: usize = 420;
/// Height of a thumbnail.
pub const THUMB_HEIGHT: usize = 120;

/// What every picture of one null shares: the null, its camera, its
/// colouring and its error scale.
#[derive(Clone, Debug)]
pub struct NullScene {
    /// The null shape.
    pub mesh: TriMesh,
    /// The camera.
    pub view: View,
    /// The colours of its positions.
    pub colouring: PositionColouring,
    /// The error scale (by its area).
    pub scale: ErrorScale,
    /// Radius of the balls of sparse maps: 1.6% of the null's bounding-box
    /// diagonal.
    pub ball_radius: f64,
}

impl NullScene {
    /// The scene of `mesh`, with `view`.
    pub fn new(mesh: TriMesh, view: View) -> Self {
        let (lo, hi) = mesh.bounding_box();
        let diagonal = mesh_core::geometry::dist(lo, hi);
        Self {
            colouring: PositionColouring::of(&mesh),
            scale: ErrorScale::new(mesh.area()),
            ball_radius: 0.016 * if diagonal.is_finite() { diagonal } else { 0.0 },
            view,
            mesh,
        }
    }

    fn panel<'a>(&self, mesh: &'a TriMesh, painting: Painting) -> Panel<'a> {
        Panel {
            mesh,
            colours: painting.vertices,
            balls: painting.balls,
            ball_radius: self.ball_radius,
        }
    }

    /// The colour transfer of `c` from the null onto `y` (null, then
    /// target), and, with per-point `errors`, the target by error.
    pub fn panels<'a>(
        &'a self,
        y: &'a TriMesh,
        c: &Correspondence,
        errors: Option<&[f32]>,
    ) -> Vec<Panel<'a>> {
        let mut panels = vec![
            self.panel(
                &self.mesh,
                colour::null_painting(&self.colouring, &self.mesh, c),
            ),
            self.panel(y, colour::transfer(&self.colouring, &self.mesh, y, c)),
        ];
        if let Some(errors) = errors {
            panels.push(self.panel(y, colour::error_painting(&self.scale, y, c, errors)));
        }
        panels
    }

    /// The full-size picture (null, transfer, error) and the thumbnail
    /// (transfer, error) of `c`.
    pub fn pictures(
        &self,
        y: &TriMesh,
        c: &Correspondence,
        errors: Option<&[f32]>,
    ) -> (Picture, Picture) {
        let panels = self.panels(y, c, errors);
        let full = render_row(&panels, &self.view, FULL_HEIGHT);
        let thumb = render_row(&panels[1..], &self.view, THUMB_HEIGHT);
        (full, thumb)
    }
}
