//! The dense rounds on the whole meshes ([`crate::dense`]): nearest
//! neighbours among the cells around each vertex's current image, then `C`
//! from the whole map by the pull-back `C = Phi_Y^T M_Y Phi_X[T]` (with
//! Y's mass), at each size from the subsample's up to `K`.
//!
//! The rounds run in f32 ([`crate::dense::SearchScalar`]), `C`'s products
//! included: what they need is the order of the candidates' distances.

use crate::dense;
use crate::params::FmParams;
use crate::prepare::Prepared;
use faer::Mat;
use mesh_core::{Cancel, MatchError};
use std::borrow::Cow;

/// Both shapes' bases as the rounds read them, at the pair's size.
pub struct Rounds<'a> {
    /// X's basis, `kx` columns.
    px: Mat<f32>,
    /// Y's basis times Y's vertex masses.
    weighted: Mat<f32>,
    /// Y's basis, row by row, `kx` wide.
    py: Vec<f32>,
    /// Y's vertex masses.
    mass_y: &'a [f64],
    windows: dense::Windows<'a>,
    /// The narrower windows of the sizes between the first and the last.
    growth_windows: dense::Windows<'a>,
    kx: usize,
    /// Checked before each search: a stopped run leaves the rounds.
    cancel: Cancel,
}

/// A map (each vertex of Y, its image on X) and its `C`.
pub type MapAndC = (Vec<u32>, Mat<f64>);

/// The map the rounds grew, its `C`, and the map and `C` of the first size
/// when they are kept for a choice between sizes.
pub struct Grown {
    /// Each vertex of Y, its image on X.
    pub map: Vec<u32>,
    /// `C` at the full size.
    pub c: Mat<f64>,
    /// The map and `C` of the first size (with `keep_better_size`).
    pub first: Option<(Vec<u32>, Mat<f64>)>,
    /// Candidates per vertex in the last round.
    pub candidates_per_vertex: f64,
    /// Rounds run, over all sizes.
    pub rounds: usize,
}

impl<'a> Rounds<'a> {
    /// The rounds between `x` and `y`, at the smaller of their basis sizes,
    /// never stopped (see [`until`](Self::until)).
    pub fn new(x: &'a Prepared, y: &'a Prepared) -> Self {
        let (phi_x, phi_y) = (&x.spectral.phi, &y.spectral.phi);
        let kx = phi_x.ncols().min(phi_y.ncols());
        let ny = phi_y.nrows();
        Self {
            px: Mat::from_fn(phi_x.nrows(), kx, |u, j| phi_x[(u, j)] as f32),
            weighted: Mat::from_fn(ny, kx, |v, i| (phi_y[(v, i)] * y.spectral.mass[v]) as f32),
            py: crate::rows_of(phi_y.subcols(0, kx))
                .into_iter()
                .map(|a| a as f32)
                .collect(),
            mass_y: &y.spectral.mass,
            windows: dense::Windows {
                cell: &x.cell,
                members: &x.members,
                hoods: &x.hoods,
            },
            growth_windows: dense::Windows {
                cell: &x.cell,
                members: &x.members,
                hoods: x.growth_hoods.as_ref().unwrap_or(&x.hoods),
            },
            kx,
            cancel: Cancel::never(),
        }
    }

    /// These rounds, stopped with [`MatchError::Stopped`] once `cancel`
    /// says so.
    pub fn until(mut self, cancel: &Cancel) -> Self {
        self.cancel = cancel.clone();
        self
    }

    /// The full size of the rounds.
    pub fn size(&self) -> usize {
        self.kx
    }

    /// `C = Phi_Y^T M_Y Phi_X[T]` of the map `t`, `size x size`.
    pub fn pull_back(&self, t: &[u32], size: usize) -> Mat<f64> {
        let mut pulled = Mat::<f32>::zeros(t.len(), size);
        for j in 0..size {
            let from = self.px.col(j);
            for (to, &u) in pulled.col_mut(j).iter_mut().zip(t) {
                *to = from[u as usize];
            }
        }
        let c32 = self.weighted.subcols(0, size).transpose() * &pulled;
        Mat::from_fn(size, size, |i, j| f64::from(c32[(i, j)]))
    }

    /// Y's rows cut to `size`.
    fn rows(&self, size: usize) -> Cow<'_, [f32]> {
        if size == self.kx {
            Cow::Borrowed(&self.py)
        } else {
            let kx = self.kx;
            Cow::Owned(
                (0..self.py.len() / kx)
                    .flat_map(|v| self.py[v * kx..v * kx + size].iter().copied())
                    .collect(),
            )
        }
    }

    /// One dense search at `size`: X's embedding carried by `C^T`, Y's as
    /// it is (see [`crate::zoomout`]); the new map and the candidates per
    /// vertex.
    fn search(&self, py: &[f32], c: &Mat<f64>, size: usize, t: &[u32]) -> (Vec<u32>, f64) {
        self.search_in(py, c, size, t, &self.windows)
    }

    /// [`search`](Self::search) within the windows `w`.
    fn search_in(
        &self,
        py: &[f32],
        c: &Mat<f64>,
        size: usize,
        t: &[u32],
        w: &dense::Windows,
    ) -> (Vec<u32>, f64) {
        let q = dense::carried_rows(self.px.as_ref(), c, size);
        dense::nearest_in_windows(py, &q, size, t, w)
    }

    /// The rounds from the first dense map `t` and `C` at size `c.nrows()`
    /// up to the full size by `dense_step`, `dense_rounds` at the first,
    /// `last_rounds` at the last and `growth_rounds` between, each size stopping early
    /// once the map no longer changes.
    pub fn grow(&self, t: Vec<u32>, c: Mat<f64>, p: &FmParams) -> Result<Grown, MatchError> {
        self.grow_on(self.first_size(t, c, p)?, p)
    }

    /// The rounds at the first size alone (the first part of
    /// [`grow`](Self::grow)).
    pub fn first_size(&self, t: Vec<u32>, c: Mat<f64>, p: &FmParams) -> Result<Grown, MatchError> {
        let size = c.nrows();
        let (map, c, rounds, candidates_per_vertex) =
            self.rounds_at(t, c, size, p.dense_rounds, &self.windows)?;
        Ok(Grown {
            map,
            c,
            first: None,
            candidates_per_vertex,
            rounds,
        })
    }

    /// A map after [`first_size`](Self::first_size) grown on to the full
    /// size (the rest of [`grow`](Self::grow)).
    pub fn grow_on(&self, mut g: Grown, p: &FmParams) -> Result<Grown, MatchError> {
        let kx = self.kx;
        while g.c.nrows() < kx {
            if p.keep_better_size && g.first.is_none() {
                g.first = Some((g.map.clone(), g.c.clone()));
            }
            let size = (g.c.nrows() + p.dense_step.max(1)).min(kx);
            let c = self.pull_back(&g.map, size);
            let (rounds, windows) = if size == kx {
                (p.last_rounds, &self.windows)
            } else {
                (p.growth_rounds.min(p.dense_rounds), &self.growth_windows)
            };
            let (map, c, run, searched) = self.rounds_at(g.map, c, size, rounds, windows)?;
            (g.map, g.c, g.candidates_per_vertex) = (map, c, searched);
            g.rounds += run;
        }
        Ok(g)
    }

    /// At most `rounds + 1` searches at `size` within `windows`, `C` pulled
    /// back between them, until the map settles: the map, its `C`, the
    /// searches run and the candidates per vertex in the last.
    fn rounds_at(
        &self,
        mut t: Vec<u32>,
        mut c: Mat<f64>,
        size: usize,
        rounds: usize,
        windows: &dense::Windows,
    ) -> Result<(Vec<u32>, Mat<f64>, usize, f64), MatchError> {
        let py = self.rows(size);
        let mut round = 0;
        loop {
            self.cancel.check()?;
            let (next, searched) = self.search_in(&py, &c, size, &t, windows);
            let settled = next == t;
            t = next;
            if settled || round == rounds {
                return Ok((t, c, round + 1, searched));
            }
            c = self.pull_back(&t, size);
            round += 1;
        }
    }

    /// A changed map's rounds again at the full size, at most `rounds`,
    /// until it settles: the map and its `C`.
    pub fn settle(&self, mut t: Vec<u32>, rounds: usize) -> Result<MapAndC, MatchError> {
        let mut c = self.pull_back(&t, self.kx);
        for _ in 0..rounds {
            self.cancel.check()?;
            let (next, _) = self.search(&self.py, &c, self.kx, &t);
            let settled = next == t;
            t = next;
            if settled {
                break;
            }
            c = self.pull_back(&t, self.kx);
        }
        Ok((t, c))
    }

    /// How far `t` and `C` leave Y's embedding from X's carried one
    /// ([`dense::embedding_residual`]), at the full size.
    pub fn residual(&self, t: &[u32], c: &Mat<f64>) -> f64 {
        let carried = dense::carried_rows(self.px.as_ref(), c, self.kx);
        dense::embedding_residual(&self.py, &carried, self.kx, t, self.mass_y)
    }
}
