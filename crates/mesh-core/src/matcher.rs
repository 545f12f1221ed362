//! The contract between the correspondence methods and the runner: the
//! [`Matcher`] trait, the correspondence types and the per-shape cache.
//!
//! # Sharing per-shape work
//!
//! A sweep matches each null shape `X` against its 45 transformed shapes `Y`, and
//! runs several methods on each pair. Work that depends on one shape only
//! (topology, Laplacians, eigenbases, factorizations, distance rows) is therefore
//! kept in the [`Shape`] itself: a `Shape` owns its mesh and a [`ShapeCache`],
//! a typed, thread-safe map from a key to an `Arc` of any value. A method asks
//! the cache for what it needs with [`ShapeCache::get_or_try_insert`]; the first
//! request computes it (concurrent requests for the same key wait for that one
//! computation), later requests from any pair or any method get the same `Arc`.
//! The runner keeps one `Shape` per null for the whole sweep and one per
//! transformed shape while its pairs run, and calls [`Matcher::prepare`] on each
//! null before its pairs, so that the expensive part is done once and up front.
//! Keys name the computation and its parameters (for example
//! `"eigenbasis/cotan"`), so two methods that need the same thing share it: the
//! eigenbasis helper [`Shape::eigenbasis`] keeps the largest basis computed so far
//! for each Laplacian and serves every smaller request from it.

use crate::error::MeshError;
use crate::geometry::Vec3;
use crate::ids::{FaceId, VertexId};
use crate::laplacian::{LaplacianKind, Operator, laplacian};
use crate::mesh::TriMesh;
use crate::spectrum::{Eigenbasis, SpectrumParams, eigenbasis};
use crate::topology::Topology;
use std::any::Any;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// A point on a surface: a vertex, or a point inside a face given by barycentric
/// coordinates (non-negative, summing to 1, in the order of the face's corners).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SurfacePoint {
    /// A vertex.
    Vertex(VertexId),
    /// A point on a face.
    Face {
        /// The face.
        face: FaceId,
        /// Barycentric coordinates.
        bary: [f64; 3],
    },
}

impl SurfacePoint {
    /// Check that the point exists on `mesh` (ids in range, barycentric
    /// coordinates finite, non-negative up to 1e-9 and summing to 1 within 1e-6).
    pub fn validate(&self, mesh: &TriMesh) -> Result<(), String> {
        match *self {
            SurfacePoint::Vertex(v) if v.idx() < mesh.n_vertices() => Ok(()),
            SurfacePoint::Vertex(v) => Err(format!(
                "vertex {v} out of range ({} vertices)",
                mesh.n_vertices()
            )),
            SurfacePoint::Face { face, bary } => {
                if face.idx() >= mesh.n_faces() {
                    return Err(format!(
                        "face {face} out of range ({} faces)",
                        mesh.n_faces()
                    ));
                }
                let s: f64 = bary.iter().sum();
                if bary.iter().any(|b| !b.is_finite() || *b < -1e-9) || (s - 1.0).abs() > 1e-6 {
                    return Err(format!(
                        "invalid barycentric coordinates {bary:?} on face {face}"
                    ));
                }
                Ok(())
            }
        }
    }

    /// Position in space.
    pub fn position(&self, mesh: &TriMesh) -> Vec3 {
        match *self {
            SurfacePoint::Vertex(v) => mesh.position(v),
            SurfacePoint::Face { face, bary } => {
                let c = mesh.face_corners(face.idx());
                let mut p = [0.0; 3];
                for k in 0..3 {
                    for d in 0..3 {
                        p[d] += bary[k] * c[k][d];
                    }
                }
                p
            }
        }
    }

    /// The vertex itself, or the corner of the face with the largest weight.
    pub fn nearest_vertex(&self, mesh: &TriMesh) -> VertexId {
        match *self {
            SurfacePoint::Vertex(v) => v,
            SurfacePoint::Face { face, bary } => {
                let k = (0..3)
                    .max_by(|&a, &b| bary[a].total_cmp(&bary[b]))
                    .unwrap_or(0);
                mesh.face(face)[k]
            }
        }
    }
}

/// Whether a method returns a match for every vertex of `Y` or for a few points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Density {
    /// One pair per vertex of `Y`, in vertex order.
    Dense,
    /// A few pairs (LB: about 10, GMDS: about 50).
    Sparse,
}

/// A correspondence between a transformed shape `Y` and its null `X`: pairs
/// `(y_k, x_k)`, plus diagnostics (name, value) the method wants reported.
#[derive(Clone, Debug, PartialEq)]
pub struct Correspondence {
    /// `(point on Y, point on X)`.
    pub pairs: Vec<(SurfacePoint, SurfacePoint)>,
    /// Dense or sparse.
    pub density: Density,
    /// Method diagnostics, such as iterations or final energy.
    pub diagnostics: Vec<(String, f64)>,
    /// Seconds the method reports for itself (an external program: its
    /// process's wall time), recorded instead of the caller's clock.
    pub reported_seconds: Option<f64>,
}

impl Correspondence {
    /// A dense vertex-to-vertex map: `map[y]` is the vertex of `X` matched to
    /// vertex `y` of `Y`.
    pub fn dense(map: &[u32]) -> Self {
        Self {
            pairs: map
                .iter()
                .enumerate()
                .map(|(y, &x)| {
                    (
                        SurfacePoint::Vertex(VertexId(y as u32)),
                        SurfacePoint::Vertex(VertexId(x)),
                    )
                })
                .collect(),
            density: Density::Dense,
            diagnostics: Vec::new(),
            reported_seconds: None,
        }
    }

    /// A sparse set of pairs.
    pub fn sparse(pairs: Vec<(SurfacePoint, SurfacePoint)>) -> Self {
        Self {
            pairs,
            density: Density::Sparse,
            diagnostics: Vec::new(),
            reported_seconds: None,
        }
    }

    /// Add a diagnostic value.
    pub fn with_diagnostic(mut self, name: &str, value: f64) -> Self {
        self.diagnostics.push((name.to_string(), value));
        self
    }

    /// Check every point against its mesh, and that a dense correspondence has one
    /// pair per vertex of `Y`, in order.
    pub fn validate(&self, y: &TriMesh, x: &TriMesh) -> Result<(), MatchError> {
        if self.pairs.is_empty() {
            return Err(MatchError::InvalidOutput {
                reason: "no pairs".into(),
            });
        }
        if self.density == Density::Dense {
            if self.pairs.len() != y.n_vertices() {
                return Err(MatchError::InvalidOutput {
                    reason: format!(
                        "dense correspondence has {} pairs for {} vertices",
                        self.pairs.len(),
                        y.n_vertices()
                    ),
                });
            }
            for (i, (p, _)) in self.pairs.iter().enumerate() {
                if *p != SurfacePoint::Vertex(VertexId(i as u32)) {
                    return Err(MatchError::InvalidOutput {
                        reason: format!("dense pair {i} does not start at vertex {i} of Y"),
                    });
                }
            }
        }
        for (k, (p, q)) in self.pairs.iter().enumerate() {
            p.validate(y).map_err(|r| MatchError::InvalidOutput {
                reason: format!("pair {k}, on Y: {r}"),
            })?;
            q.validate(x).map_err(|r| MatchError::InvalidOutput {
                reason: format!("pair {k}, on X: {r}"),
            })?;
        }
        Ok(())
    }

    /// The vertex of `X` matched to each vertex of `Y` for a dense map (face points
    /// rounded to their nearest corner); `None` for a sparse correspondence.
    pub fn vertex_map(&self, x: &TriMesh) -> Option<Vec<u32>> {
        (self.density == Density::Dense).then(|| {
            self.pairs
                .iter()
                .map(|(_, q)| q.nearest_vertex(x).0)
                .collect()
        })
    }
}

/// Why a method could not produce a correspondence.
#[derive(Debug, thiserror::Error)]
pub enum MatchError {
    /// A mesh operation failed (bad mesh, solver did not converge...).
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A method parameter is invalid.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The field.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// The method ran but its output is unusable.
    #[error("invalid correspondence: {reason}")]
    InvalidOutput {
        /// What is wrong.
        reason: String,
    },
    /// The method failed for a reason of its own.
    #[error("{reason}")]
    Failed {
        /// What happened.
        reason: String,
    },
    /// The method gave up, or was stopped, at its time limit.
    #[error("no answer within {seconds:.1} s")]
    TimedOut {
        /// The limit.
        seconds: f64,
    },
    /// An error of the method's own type (for example an external program's).
    #[error(transparent)]
    Method(Box<dyn std::error::Error + Send + Sync>),
    /// A per-shape computation failed: which shape (its role and file when
    /// the caller said, see [`Shape::with_origin`]), and why.
    #[error("{shape}: {source}")]
    InShape {
        /// The shape, as [`Shape::origin`] names it.
        shape: String,
        /// What failed.
        source: Box<MatchError>,
    },
}

type Slot = Arc<Mutex<Option<Arc<dyn Any + Send + Sync>>>>;

/// A thread-safe cache of per-shape results, keyed by name. See the module docs.
#[derive(Default)]
pub struct ShapeCache {
    slots: Mutex<HashMap<String, Slot>>,
}

impl std::fmt::Debug for ShapeCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let keys: Vec<String> = self
            .slots
            .lock()
            .map(|s| s.keys().cloned().collect())
            .unwrap_or_default();
        f.debug_struct("ShapeCache").field("keys", &keys).finish()
    }
}

impl ShapeCache {
    /// The value under `key`, computing it with `make` if absent. Concurrent calls
    /// with the same key compute it once; a failed computation is not cached. A
    /// value stored under `key` with another type is an error, never a panic.
    pub fn get_or_try_insert<T, E>(
        &self,
        key: &str,
        make: impl FnOnce() -> Result<T, E>,
    ) -> Result<Arc<T>, E>
    where
        T: Any + Send + Sync,
        E: From<MatchError>,
    {
        let slot = {
            let mut slots = self.slots.lock().unwrap_or_else(|p| p.into_inner());
            slots.entry(key.to_string()).or_default().clone()
        };
        let mut guard = slot.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(v) = guard.as_ref() {
            return v.clone().downcast::<T>().map_err(|_| {
                E::from(MatchError::Failed {
                    reason: format!("cache key `{key}` holds a value of another type"),
                })
            });
        }
        let v = Arc::new(make()?);
        *guard = Some(v.clone());
        Ok(v)
    }

    /// The value under `key`, if present and of type `T`.
    pub fn get<T: Any + Send + Sync>(&self, key: &str) -> Option<Arc<T>> {
        let slot = self.slots.lock().ok()?.get(key)?.clone();
        let guard = slot.lock().ok()?;
        guard.as_ref()?.clone().downcast::<T>().ok()
    }

    /// Keys currently held.
    pub fn keys(&self) -> Vec<String> {
        let mut k: Vec<String> = self
            .slots
            .lock()
            .map(|s| s.keys().cloned().collect())
            .unwrap_or_default();
        k.sort();
        k
    }

    /// Drop everything.
    pub fn clear(&self) {
        if let Ok(mut s) = self.slots.lock() {
            s.clear();
        }
    }
}

/// A shape in a sweep: its name, its mesh and its cache of per-shape results.
#[derive(Debug)]
pub struct Shape {
    name: String,
    origin: Option<String>,
    mesh: Arc<TriMesh>,
    cache: ShapeCache,
    bases: Mutex<HashMap<LaplacianKind, Arc<Eigenbasis>>>,
}

impl Shape {
    /// Wrap a mesh.
    pub fn new(name: impl Into<String>, mesh: TriMesh) -> Self {
        Self {
            name: name.into(),
            origin: None,
            mesh: Arc::new(mesh),
            cache: ShapeCache::default(),
            bases: Mutex::new(HashMap::new()),
        }
    }

    /// The shape's name (for example `0002.isometry.3`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Say where the shape comes from, for error messages (for example
    /// `Y = data/0002.holes.3.off`).
    pub fn with_origin(mut self, origin: impl Into<String>) -> Self {
        self.origin = Some(origin.into());
        self
    }

    /// The shape as error messages name it: its origin, else its name.
    pub fn origin(&self) -> &str {
        self.origin.as_deref().unwrap_or(&self.name)
    }

    /// `error` as this shape's (unless it already names a shape).
    pub fn blame(&self, error: MatchError) -> MatchError {
        match error {
            e @ MatchError::InShape { .. } => e,
            e @ (MatchError::TimedOut { .. } | MatchError::InvalidParameter { .. }) => e,
            e => MatchError::InShape {
                shape: self.origin().to_string(),
                source: Box::new(e),
            },
        }
    }

    /// A per-shape result under `key` in the shape's cache, computed once
    /// with `make`; a failure names the shape.
    pub fn cached<T: Any + Send + Sync>(
        &self,
        key: &str,
        make: impl FnOnce() -> Result<T, MatchError>,
    ) -> Result<Arc<T>, MatchError> {
        self.cache
            .get_or_try_insert(key, make)
            .map_err(|e| self.blame(e))
    }

    /// The mesh.
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// The per-shape cache.
    pub fn cache(&self) -> &ShapeCache {
        &self.cache
    }

    /// The topology, computed once.
    pub fn topology(&self) -> Result<Arc<Topology>, MatchError> {
        self.cached("topology", || Ok(Topology::new(&self.mesh)))
    }

    /// A Laplacian, computed once.
    pub fn operator(&self, kind: LaplacianKind) -> Result<Arc<Operator>, MatchError> {
        let topo = self.topology()?;
        self.cached(&format!("laplacian/{}", kind.name()), || {
            laplacian(&self.mesh, &topo, kind).map_err(MatchError::from)
        })
    }

    /// An eigenbasis with at least `k` pairs (the first `k` columns are the `k`
    /// smallest). The largest basis computed so far for each Laplacian serves every
    /// smaller request; a larger request replaces it.
    pub fn eigenbasis(&self, kind: LaplacianKind, k: usize) -> Result<Arc<Eigenbasis>, MatchError> {
        // Hold the lock while computing: two methods asking for the same basis at
        // once must not both compute it.
        let mut bases = self.bases.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(b) = bases.get(&kind)
            && b.k() >= k
        {
            return Ok(b.clone());
        }
        let op = self.operator(kind)?;
        let b =
            Arc::new(eigenbasis(&op, &SpectrumParams::new(k)).map_err(|e| self.blame(e.into()))?);
        bases.insert(kind, b.clone());
        Ok(b)
    }
}

/// A correspondence method. Implementations are parameterized structs (validated
/// on construction); see `docs/architecture.md` for adding one.
pub trait Matcher: Send + Sync {
    /// Short identifier used on the command line and in result files (`sm1`, `lb2`...).
    fn name(&self) -> &str;

    /// Dense or sparse output.
    fn density(&self) -> Density;

    /// Per-shape precomputation, stored in `shape.cache()`. The runner calls this
    /// once for each null shape before its pairs; the default does nothing (the
    /// method then computes what it needs lazily, still once, through the cache).
    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        let _ = shape;
        Ok(())
    }

    /// Match the transformed shape `target` (Y) to the null shape `null` (X).
    fn correspond(&self, null: &Shape, target: &Shape) -> Result<Correspondence, MatchError>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn cache_computes_once_across_threads() {
        let cache = ShapeCache::default();
        let calls = AtomicUsize::new(0);
        std::thread::scope(|s| {
            for _ in 0..8 {
                s.spawn(|| {
                    let v = cache
                        .get_or_try_insert("answer", || {
                            calls.fetch_add(1, Ordering::SeqCst);
                            std::thread::sleep(std::time::Duration::from_millis(20));
                            Ok::<_, MatchError>(42u64)
                        })
                        .unwrap();
                    assert_eq!(*v, 42);
                });
            }
        });
        assert_eq!(calls.load(Ordering::SeqCst), 1);
        // Wrong type: an error, not a panic.
        assert!(
            cache
                .get_or_try_insert("answer", || Ok::<_, MatchError>(1.0f32))
                .is_err()
        );
        // Failures are not cached.
        let r: Result<Arc<u8>, MatchError> =
            cache.get_or_try_insert("f", || Err(MatchError::Failed { reason: "x".into() }));
        assert!(r.is_err());
        assert_eq!(
            *cache
                .get_or_try_insert("f", || Ok::<_, MatchError>(3u8))
                .unwrap(),
            3
        );
    }

    #[test]
    fn eigenbasis_is_shared_between_requests() {
        let s = Shape::new("sphere", shapes::icosphere(2, 1.0));
        let b10 = s.eigenbasis(LaplacianKind::Cotan, 10).unwrap();
        let b5 = s.eigenbasis(LaplacianKind::Cotan, 5).unwrap();
        assert!(Arc::ptr_eq(&b10, &b5));
        let b20 = s.eigenbasis(LaplacianKind::Cotan, 20).unwrap();
        assert_eq!(b20.k(), 20);
        for i in 0..10 {
            assert!((b20.values[i] - b10.values[i]).abs() < 1e-9);
        }
    }

    #[test]
    fn correspondence_validation() {
        let m = shapes::tetrahedron();
        let c = Correspondence::dense(&[0, 1, 2, 3]);
        assert!(c.validate(&m, &m).is_ok());
        assert_eq!(c.vertex_map(&m), Some(vec![0, 1, 2, 3]));
        assert!(Correspondence::dense(&[0, 1, 2]).validate(&m, &m).is_err());
        assert!(
            Correspondence::dense(&[0, 1, 2, 9])
                .validate(&m, &m)
                .is_err()
        );
        let face = SurfacePoint::Face {
            face: FaceId(0),
            bary: [0.2, 0.7, 0.1],
        };
        let s = Correspondence::sparse(vec![(SurfacePoint::Vertex(VertexId(0)), face)]);
        assert!(s.validate(&m, &m).is_ok());
        assert_eq!(face.nearest_vertex(&m), m.face(FaceId(0))[1]);
        let bad = SurfacePoint::Face {
            face: FaceId(0),
            bary: [0.5, 0.7, f64::NAN],
        };
        assert!(
            Correspondence::sparse(vec![(bad, bad)])
                .validate(&m, &m)
                .is_err()
        );
    }
}
