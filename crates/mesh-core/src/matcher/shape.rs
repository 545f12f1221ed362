//! The shapes of a sweep and their cache of per-shape results (see the
//! [parent module](super) on sharing per-shape work).

use super::MatchError;
use crate::mesh::TriMesh;
use crate::spectral::laplacian::{LaplacianKind, Operator, laplacian};
use crate::spectral::spectrum::{Eigenbasis, SpectrumParams, eigenbasis};
use crate::topology::Topology;
use std::any::Any;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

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
}
