//! Geodesic distance fields on a null shape, computed per source vertex and
//! kept in a bounded cache, so that methods evaluated on the same pair, and
//! pairs sharing ground-truth vertices, share their fields.
//!
//! A field is first computed only as far as its request needs: fast marching
//! stops once the requested target vertices are reached (values beyond are
//! left infinite). A later request that needs more of a truncated field gets
//! the whole field, which is kept; so evaluating methods one by one costs at
//! most one truncated and one whole field per source, and evaluating them
//! together ([`crate::Evaluator::score_all`]) one truncated field covering all.

use crate::error::{BenchError, Result};
use geodesics::{Engine, Method};
use mesh_core::TriMesh;
use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};

/// Default memory budget of a cache, in bytes.
pub const DEFAULT_BUDGET: usize = 1 << 30;

/// One cached field.
#[derive(Debug)]
struct Entry {
    row: Arc<Vec<f32>>,
    complete: bool,
}

/// Distance fields of one null, from any vertex, computed on demand.
#[derive(Debug)]
pub struct FieldCache {
    engine: Engine,
    n: usize,
    capacity: usize,
    rows: Mutex<HashMap<u32, Entry>>,
    computed: Mutex<usize>,
}

impl FieldCache {
    /// Prepare `method` on `mesh`; keep at most `budget` bytes of fields
    /// (stored as `f32`, at least 64 rows).
    pub fn new(mesh: &TriMesh, method: Method, budget: usize) -> Result<Self> {
        let topo = mesh.topology();
        let engine = Engine::new(method, mesh, &topo)?;
        let n = mesh.n_vertices();
        Ok(Self {
            engine,
            n,
            capacity: (budget / (4 * n.max(1))).max(64),
            rows: Mutex::new(HashMap::new()),
            computed: Mutex::new(0),
        })
    }

    /// How many fields have been computed so far (cache misses).
    pub fn computed(&self) -> usize {
        self.computed.lock().map(|c| *c).unwrap_or(0)
    }

    /// The geodesic engine the fields come from.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// Number of vertices of the null.
    pub fn n_vertices(&self) -> usize {
        self.n
    }

    /// For each `(source, targets)`, a field from `source` whose values are
    /// final (finite where reachable) at least at `targets`. Missing fields are
    /// computed in parallel; when the cache is full, other fields are dropped.
    pub fn fields(&self, requests: &[(u32, Vec<u32>)]) -> Result<Vec<Arc<Vec<f32>>>> {
        // Merge the targets of each source.
        let mut wanted: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
        for (s, t) in requests {
            wanted.entry(*s).or_default().extend(t);
        }
        let mut todo: Vec<(u32, Vec<u32>)> = Vec::new();
        // The fields found here are held, not looked up again: another
        // caller (pairs scored at the same time) may evict them meanwhile.
        let mut have: HashMap<u32, Arc<Vec<f32>>> = HashMap::new();
        {
            let rows = self.rows.lock().map_err(|_| poisoned())?;
            for (s, mut t) in wanted {
                match rows.get(&s) {
                    Some(e) if e.complete || t.iter().all(|&v| e.row[v as usize].is_finite()) => {
                        have.insert(s, e.row.clone());
                    }
                    // A truncated field that falls short: compute it whole.
                    Some(_) => todo.push((s, Vec::new())),
                    None => {
                        t.sort_unstable();
                        t.dedup();
                        // No target: nothing to stop at, so the whole field.
                        todo.push((s, t));
                    }
                }
            }
        }
        let fresh: Mutex<HashMap<u32, Entry>> = Mutex::new(HashMap::new());
        if !todo.is_empty() {
            self.engine.rows_until(&todo, |i, row, _| {
                let r: Vec<f32> = row.iter().map(|&d| d as f32).collect();
                if let Ok(mut f) = fresh.lock() {
                    f.insert(
                        todo[i].0,
                        Entry {
                            row: Arc::new(r),
                            complete: todo[i].1.is_empty(),
                        },
                    );
                }
            })?;
            if let Ok(mut c) = self.computed.lock() {
                *c += todo.len();
            }
        }
        let fresh = fresh.into_inner().map_err(|_| poisoned())?;
        let mut rows = self.rows.lock().map_err(|_| poisoned())?;
        let out = requests
            .iter()
            .map(|(s, _)| {
                fresh
                    .get(s)
                    .map(|e| e.row.clone())
                    .or_else(|| have.get(s).cloned())
                    .ok_or(BenchError::MissingField { vertex: *s })
            })
            .collect::<Result<Vec<_>>>()?;
        let excess = (rows.len() + fresh.len()).saturating_sub(self.capacity);
        if excess > 0 {
            let drop: Vec<u32> = rows
                .keys()
                .copied()
                .filter(|k| !fresh.contains_key(k))
                .take(excess)
                .collect();
            for k in drop {
                rows.remove(&k);
            }
        }
        for (k, v) in fresh {
            if rows.len() < self.capacity || rows.contains_key(&k) {
                rows.insert(k, v);
            }
        }
        Ok(out)
    }
}

fn poisoned() -> BenchError {
    BenchError::Panicked {
        during: "a use of the field cache",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_held_while_another_caller_evicts_them() {
        // 64 rows at most: one caller keeps asking for 40 cached sources and
        // one new one, while another fills the cache with new sources.
        let mesh = mesh_core::shapes::icosphere(3, 1.0);
        let n = mesh.n_vertices() as u32;
        let cache = FieldCache::new(&mesh, Method::Dijkstra, 1).unwrap();
        assert_eq!(cache.capacity, 64);
        let kept: Vec<(u32, Vec<u32>)> = (0..40).map(|s| (s, vec![])).collect();
        std::thread::scope(|scope| {
            let a = scope.spawn(|| {
                for i in 0..150u32 {
                    let mut req = kept.clone();
                    req.push((40 + i % (n - 40), vec![]));
                    let rows = cache.fields(&req).unwrap();
                    for ((s, _), r) in req.iter().zip(&rows) {
                        assert_eq!(r[*s as usize], 0.0);
                    }
                }
            });
            let b = scope.spawn(|| {
                for i in 0..150u32 {
                    let req: Vec<(u32, Vec<u32>)> =
                        (0..60).map(|j| ((i * 60 + j) % n, vec![])).collect();
                    cache.fields(&req).unwrap();
                }
            });
            a.join().unwrap();
            b.join().unwrap();
        });
    }
}
