//! The shapes of a sweep and their cache of per-shape results (see the
//! [parent module](super) on sharing per-shape work).

use super::MatchError;
use super::cache::{CacheKey, ShapeCache};
use crate::mesh::TriMesh;
use crate::spectral::laplacian::{LaplacianKind, Operator, laplacian};
use crate::spectral::spectrum::{Eigenbasis, SpectrumParams, eigenbasis_until};
use crate::topology::Topology;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// The cache key of a shape's topology.
#[derive(Debug, Hash, PartialEq, Eq)]
struct TopologyKey;

impl CacheKey for TopologyKey {
    type Value = Topology;
}

/// The cache key of a shape's Laplacian of one kind.
#[derive(Debug, Hash, PartialEq, Eq)]
struct OperatorKey(LaplacianKind);

impl CacheKey for OperatorKey {
    type Value = Operator;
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
            e @ (MatchError::TimedOut { .. }
            | MatchError::Stopped(_)
            | MatchError::Mesh(crate::MeshError::Stopped(_))
            | MatchError::InvalidParameter { .. }) => e,
            e => MatchError::InShape {
                shape: self.origin().to_string(),
                source: Box::new(e),
            },
        }
    }

    /// The per-shape result under `key`, computed once with `make(&key)`; a
    /// failure names the shape.
    pub fn cached<K: CacheKey>(
        &self,
        key: K,
        make: impl FnOnce(&K) -> Result<K::Value, MatchError>,
    ) -> Result<Arc<K::Value>, MatchError> {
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
        self.cached(TopologyKey, |_| Ok(Topology::new(&self.mesh)))
    }

    /// A Laplacian, computed once.
    pub fn operator(&self, kind: LaplacianKind) -> Result<Arc<Operator>, MatchError> {
        let topo = self.topology()?;
        self.cached(OperatorKey(kind), |key| {
            laplacian(&self.mesh, &topo, key.0).map_err(MatchError::from)
        })
    }

    /// An eigenbasis with at least `k` pairs (the first `k` columns are the `k`
    /// smallest). The largest basis computed so far for each Laplacian serves every
    /// smaller request; a larger request replaces it.
    pub fn eigenbasis(&self, kind: LaplacianKind, k: usize) -> Result<Arc<Eigenbasis>, MatchError> {
        self.eigenbasis_until(kind, k, &crate::Cancel::never())
    }

    /// [`Shape::eigenbasis`], stopped once `cancel` says so (a stopped
    /// computation keeps nothing: the next request computes it again).
    pub fn eigenbasis_until(
        &self,
        kind: LaplacianKind,
        k: usize,
        cancel: &crate::Cancel,
    ) -> Result<Arc<Eigenbasis>, MatchError> {
        // Hold the lock while computing: two methods asking for the same basis at
        // once must not both compute it.
        let mut bases = self.bases.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(b) = bases.get(&kind)
            && b.k() >= k
        {
            return Ok(b.clone());
        }
        let op = self.operator(kind)?;
        let b = Arc::new(
            eigenbasis_until(&op, &SpectrumParams::new(k), cancel)
                .map_err(|e| self.blame(e.into()))?,
        );
        bases.insert(kind, b.clone());
        Ok(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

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
