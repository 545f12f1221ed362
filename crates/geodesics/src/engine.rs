//! The engine interface: which method, prepared once per mesh, answering
//! single fields, truncated fields and streams of rows.

use crate::{Dijkstra, FastMarching, FieldWork, HeatMethod, HeatParams, Source};
use mesh_core::sampling::DistanceField;
use mesh_core::{CacheKey, MatchError, Result, Shape, Topology, TriMesh};
use rayon::prelude::*;
use std::sync::Arc;

/// Which engine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// Edge-graph shortest paths.
    Dijkstra,
    /// Fast marching.
    Fmm,
    /// The heat method.
    Heat,
}

impl Method {
    /// The name used on command lines.
    pub fn name(self) -> &'static str {
        match self {
            Method::Dijkstra => "dijkstra",
            Method::Fmm => "fmm",
            Method::Heat => "heat",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "dijkstra" => Ok(Method::Dijkstra),
            "fmm" => Ok(Method::Fmm),
            "heat" => Ok(Method::Heat),
            _ => Err(format!(
                "unknown geodesic method `{s}` (expected fmm, heat or dijkstra)"
            )),
        }
    }
}

/// A geodesic engine prepared for one mesh.
#[derive(Debug)]
pub enum Engine {
    /// Edge-graph shortest paths.
    Dijkstra(Dijkstra),
    /// Fast marching.
    Fmm(FastMarching),
    /// The heat method.
    Heat(Box<HeatMethod>),
}

impl Engine {
    /// Prepare `method` for `mesh` (the heat method with default parameters).
    pub fn new(method: Method, mesh: &TriMesh, topo: &Topology) -> Result<Self> {
        Ok(match method {
            Method::Dijkstra => Engine::Dijkstra(Dijkstra::new(mesh, topo)),
            Method::Fmm => Engine::Fmm(FastMarching::new(mesh, topo)),
            Method::Heat => Engine::Heat(Box::new(HeatMethod::new(
                mesh,
                topo,
                HeatParams::default(),
            )?)),
        })
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        match self {
            Engine::Dijkstra(e) => e.n_vertices(),
            Engine::Fmm(e) => e.n_vertices(),
            Engine::Heat(e) => e.n_vertices(),
        }
    }

    /// The method this engine implements.
    pub fn method(&self) -> Method {
        match self {
            Engine::Dijkstra(_) => Method::Dijkstra,
            Engine::Fmm(_) => Method::Fmm,
            Engine::Heat(_) => Method::Heat,
        }
    }

    /// Distances from the nearest of `sources` to every vertex.
    pub fn distances(&self, sources: &[Source], out: &mut [f64]) -> Result<()> {
        match self {
            Engine::Dijkstra(e) => e.distances_until(sources, out, &[]),
            Engine::Fmm(e) => e.distances_until(sources, out, &[]),
            Engine::Heat(e) => e.distances(sources, out),
        }
    }

    /// Distances from `sources`, final at least at `targets` (every vertex if
    /// empty). Dijkstra and fast marching stop once the targets are reached and
    /// set the vertices they did not reach to infinity, so every finite value
    /// is final; the heat method solves everywhere.
    pub fn distances_until(
        &self,
        sources: &[Source],
        out: &mut [f64],
        targets: &[u32],
    ) -> Result<()> {
        match self {
            Engine::Dijkstra(e) => e.distances_until(sources, out, targets),
            Engine::Fmm(e) => e.distances_until(sources, out, targets),
            Engine::Heat(e) => e.distances(sources, out),
        }
    }

    /// Like [`Engine::rows`] for requests `(source, targets)`, each row computed
    /// by [`Engine::distances_until`] and handed to `sink(i, row, reached)`
    /// with the number of its finite values. Fast marching reuses one
    /// [`FieldWork`] per task, so a field costs what it reaches.
    pub fn rows_until(
        &self,
        requests: &[(u32, Vec<u32>)],
        sink: impl Fn(usize, &[f64], usize) + Sync,
    ) -> Result<()> {
        let n = self.n_vertices();
        if let Engine::Fmm(e) = self {
            return requests.par_iter().enumerate().try_for_each_init(
                || FieldWork::new(n),
                |work, (i, (s, targets))| -> Result<()> {
                    e.field_until(&[Source::Vertex(*s)], targets, work)?;
                    sink(i, work.row(), work.settled().len());
                    Ok(())
                },
            );
        }
        requests.par_iter().enumerate().try_for_each_init(
            || vec![0.0; n],
            |row, (i, (s, targets))| -> Result<()> {
                self.distances_until(&[Source::Vertex(*s)], row, targets)?;
                sink(i, row, row.iter().filter(|d| d.is_finite()).count());
                Ok(())
            },
        )
    }

    /// One field per source vertex, handed to `sink(i, row)` as it is computed
    /// (in parallel, in no particular order); at most one row per thread (or per
    /// heat block of 8) is held at a time.
    pub fn rows(&self, sources: &[u32], sink: impl Fn(usize, &[f64]) + Sync) -> Result<()> {
        let n = self.n_vertices();
        if let Engine::Fmm(e) = self {
            // One source per task, so that the threads share the work evenly.
            return sources.par_iter().enumerate().try_for_each_init(
                || FieldWork::new(n),
                |work, (i, &s)| -> Result<()> {
                    e.field_until(&[Source::Vertex(s)], &[], work)?;
                    sink(i, work.row());
                    Ok(())
                },
            );
        }
        if !matches!(self, Engine::Heat(_)) {
            return sources.par_iter().enumerate().try_for_each_init(
                || vec![0.0; n],
                |row, (i, &s)| -> Result<()> {
                    self.distances(&[Source::Vertex(s)], row)?;
                    sink(i, row);
                    Ok(())
                },
            );
        }
        const BLOCK: usize = 8;
        sources
            .par_chunks(BLOCK)
            .enumerate()
            .try_for_each(|(c, chunk)| -> Result<()> {
                match self {
                    Engine::Heat(h) => {
                        let srcs: Vec<[Source; 1]> =
                            chunk.iter().map(|&s| [Source::Vertex(s)]).collect();
                        let refs: Vec<&[Source]> = srcs.iter().map(|s| &s[..]).collect();
                        let mut rows = vec![vec![0.0; n]; chunk.len()];
                        let mut outs: Vec<&mut [f64]> =
                            rows.iter_mut().map(|r| &mut r[..]).collect();
                        h.distances_batch(&refs, &mut outs)?;
                        for (i, r) in rows.iter().enumerate() {
                            sink(c * BLOCK + i, r);
                        }
                    }
                    _ => {
                        let mut row = vec![0.0; n];
                        for (i, &s) in chunk.iter().enumerate() {
                            self.distances(&[Source::Vertex(s)], &mut row)?;
                            sink(c * BLOCK + i, &row);
                        }
                    }
                }
                Ok(())
            })
    }
}

/// The cache key of a shape's engine: the method.
#[derive(Debug, Hash, PartialEq, Eq)]
struct EngineKey(Method);

impl CacheKey for EngineKey {
    type Value = Engine;
}

/// The engine `method` of a shape, built once and kept in the shape's cache,
/// so that every method and pair using that shape shares it.
pub fn shape_engine(shape: &Shape, method: Method) -> std::result::Result<Arc<Engine>, MatchError> {
    let topo = shape.topology()?;
    shape.cached(EngineKey(method), |key| {
        Engine::new(key.0, shape.mesh(), &topo).map_err(MatchError::from)
    })
}

impl DistanceField for Engine {
    fn n_vertices(&self) -> usize {
        Engine::n_vertices(self)
    }

    fn distances_from(&self, source: u32, out: &mut [f64]) -> Result<()> {
        self.distances(&[Source::Vertex(source)], out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interpolate;
    use mesh_core::SurfacePoint;

    #[test]
    fn truncated_fields_agree_where_they_are_finite() {
        let m = mesh_core::shapes::icosphere(3, 1.0);
        let t = m.topology();
        for method in [Method::Fmm, Method::Dijkstra] {
            let e = Engine::new(method, &m, &t).unwrap();
            let mut full = vec![0.0; m.n_vertices()];
            e.distances(&[Source::Vertex(0)], &mut full).unwrap();
            let mut part = vec![0.0; m.n_vertices()];
            // Two neighbours of the source.
            let near: Vec<u32> = t.vertex_neighbors.row(0)[..2].to_vec();
            e.distances_until(&[Source::Vertex(0)], &mut part, &near)
                .unwrap();
            assert!(near.iter().all(|&v| part[v as usize].is_finite()));
            let finite = part.iter().filter(|d| d.is_finite()).count();
            assert!(finite < m.n_vertices() / 2, "{method:?}: {finite} reached");
            for (a, b) in part.iter().zip(&full) {
                assert!(!a.is_finite() || a == b, "{method:?}");
            }
            assert!(
                e.distances_until(&[Source::Vertex(0)], &mut part, &[9999])
                    .is_err()
            );
        }
    }
    use mesh_core::shapes;

    /// A flat grid: fast marching is exact (point-source updates), Dijkstra an
    /// upper bound, the heat method within a few percent.
    #[test]
    fn flat_grid_against_euclidean_distance() {
        let g = shapes::grid(40, 40, 0.05);
        let t = g.topology();
        let src = 20 * 41 + 20;
        let p = g.positions();
        let exact: Vec<f64> = p
            .iter()
            .map(|q| mesh_core::geometry::dist(*q, p[src]))
            .collect();
        for (m, max_tol, mean_tol) in [
            (Method::Fmm, 1e-9, 1e-9),
            (Method::Heat, 0.1, 0.04),
            (Method::Dijkstra, f64::INFINITY, 0.1),
        ] {
            let e = Engine::new(m, &g, &t).unwrap();
            let mut row = vec![0.0; g.n_vertices()];
            e.distances(&[Source::Vertex(src as u32)], &mut row)
                .unwrap();
            assert_eq!(row[src], 0.0, "{m:?}");
            let mut mean = 0.0;
            for v in 0..g.n_vertices() {
                if v == src {
                    continue;
                }
                let rel = (row[v] - exact[v]) / exact[v];
                mean += rel.abs() / (g.n_vertices() - 1) as f64;
                assert!(
                    rel.abs() <= max_tol,
                    "{m:?} vertex {v}: {} vs {}",
                    row[v],
                    exact[v]
                );
                if m == Method::Dijkstra {
                    assert!(rel >= -1e-12, "Dijkstra is an upper bound");
                }
            }
            assert!(mean <= mean_tol, "{m:?}: mean relative error {mean}");
        }
    }

    #[test]
    fn face_point_sources_and_bad_sources() {
        let g = shapes::grid(10, 10, 1.0);
        let t = g.topology();
        let e = Engine::new(Method::Fmm, &g, &t).unwrap();
        let face = mesh_core::FaceId(0);
        let bary = [0.25, 0.25, 0.5];
        let sp = SurfacePoint::Face { face, bary };
        let x = sp.position(&g);
        let mut row = vec![0.0; g.n_vertices()];
        e.distances(&[Source::Point(sp)], &mut row).unwrap();
        for (v, q) in g.positions().iter().enumerate() {
            let ex = mesh_core::geometry::dist(*q, x);
            // Upper-bound edge updates where the front reaches a vertex before the
            // triangle its ray crosses is complete: 2.5% at worst on this grid.
            assert!(
                (row[v] - ex).abs() <= 0.03 * ex,
                "vertex {v}: {} vs {ex}",
                row[v]
            );
        }
        for c in mesh_core::TriMesh::face(&g, face) {
            // The face's corners start from their straight-line distances.
            assert_eq!(row[c.idx()], mesh_core::geometry::dist(g.position(c), x));
        }
        // Interpolation is exact on linear fields.
        let xs: Vec<f64> = g.positions().iter().map(|q| 2.0 * q[0] - q[1]).collect();
        assert!((interpolate(&g, &xs, &sp) - (2.0 * x[0] - x[1])).abs() < 1e-12);
        assert!(e.distances(&[Source::Vertex(999)], &mut row).is_err());
        assert!(e.distances(&[], &mut row).is_err());
        let mut short = vec![0.0; 3];
        assert!(e.distances(&[Source::Vertex(0)], &mut short).is_err());
    }

    #[test]
    fn streamed_rows_match_single_fields() {
        let m = shapes::icosphere(2, 1.0);
        let t = m.topology();
        let sources: Vec<u32> = (0..19).map(|i| i * 8).collect();
        for method in [Method::Heat, Method::Fmm, Method::Dijkstra] {
            let e = Engine::new(method, &m, &t).unwrap();
            let got = std::sync::Mutex::new(vec![Vec::new(); sources.len()]);
            e.rows(&sources, |i, row| got.lock().unwrap()[i] = row.to_vec())
                .unwrap();
            let got = got.into_inner().unwrap();
            for (i, &s) in sources.iter().enumerate() {
                let mut one = vec![0.0; m.n_vertices()];
                e.distances(&[Source::Vertex(s)], &mut one).unwrap();
                for v in 0..one.len() {
                    assert!(
                        (got[i][v] - one[v]).abs() < 1e-9,
                        "{method:?} source {s} vertex {v}"
                    );
                }
            }
        }
    }
}
