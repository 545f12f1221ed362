//! The per-shape cache, keyed by typed keys (see the [parent module](super)
//! on sharing per-shape work).

use std::any::{Any, TypeId};
use std::collections::HashMap;
use std::fmt::Debug;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::sync::{Arc, Mutex};

/// A key of the per-shape cache: a type per kind of cached value, whose
/// fields are the parameters that value depends on. The value is computed
/// from the key alone ([`ShapeCache::get_or_try_insert`] hands the key to the
/// computation), so a parameter missing from the key cannot be read, and the
/// type of the value follows from the key's.
pub trait CacheKey: Hash + Eq + Debug + Send + Sync + 'static {
    /// What is cached under keys of this type.
    type Value: Send + Sync + 'static;
}

/// An `f64` parameter in a cache key: equal when the bits are equal.
#[derive(Clone, Copy, Debug)]
pub struct KeyF64(pub f64);

impl PartialEq for KeyF64 {
    fn eq(&self, other: &Self) -> bool {
        self.0.to_bits() == other.0.to_bits()
    }
}

impl Eq for KeyF64 {}

impl Hash for KeyF64 {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.0.to_bits().hash(state);
    }
}

/// One key and its value, computed at most once.
struct Entry<K: CacheKey> {
    key: K,
    value: Mutex<Option<Arc<K::Value>>>,
}

/// An entry of any key type, with the key as [`ShapeCache::keys`] lists it.
type AnyEntry = (String, Arc<dyn Any + Send + Sync>);

/// A thread-safe cache of per-shape results. See the module docs.
#[derive(Default)]
pub struct ShapeCache {
    /// Entries by the hash of (key type, key); a bucket holds the entries
    /// whose hashes collide.
    entries: Mutex<HashMap<u64, Vec<AnyEntry>>>,
}

impl Debug for ShapeCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShapeCache")
            .field("keys", &self.keys())
            .finish()
    }
}

impl ShapeCache {
    /// The value under `key`, computing it with `make(&key)` if absent.
    /// Concurrent calls with equal keys compute it once; a failed computation
    /// is not cached.
    pub fn get_or_try_insert<K: CacheKey, E>(
        &self,
        key: K,
        make: impl FnOnce(&K) -> Result<K::Value, E>,
    ) -> Result<Arc<K::Value>, E> {
        let entry = self.entry(key);
        let mut value = entry.value.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(v) = value.as_ref() {
            return Ok(v.clone());
        }
        let v = Arc::new(make(&entry.key)?);
        *value = Some(v.clone());
        Ok(v)
    }

    /// The bucket `key` falls in: the hash of its type and value.
    fn bucket_of<K: CacheKey>(key: &K) -> u64 {
        let mut hasher = DefaultHasher::new();
        TypeId::of::<K>().hash(&mut hasher);
        key.hash(&mut hasher);
        hasher.finish()
    }

    /// The entry equal to `key` in `bucket`, if any.
    fn find<K: CacheKey>(bucket: &[AnyEntry], key: &K) -> Option<Arc<Entry<K>>> {
        bucket.iter().find_map(|(_, e)| {
            e.clone()
                .downcast::<Entry<K>>()
                .ok()
                .filter(|e| e.key == *key)
        })
    }

    /// The entry of `key`, created empty if absent.
    fn entry<K: CacheKey>(&self, key: K) -> Arc<Entry<K>> {
        let mut entries = self.entries.lock().unwrap_or_else(|p| p.into_inner());
        let bucket = entries.entry(Self::bucket_of(&key)).or_default();
        Self::find(bucket, &key).unwrap_or_else(|| {
            let label = format!("{key:?}");
            let e = Arc::new(Entry {
                key,
                value: Mutex::new(None),
            });
            bucket.push((label, e.clone()));
            e
        })
    }

    /// The value under `key`, if computed.
    pub fn get<K: CacheKey>(&self, key: &K) -> Option<Arc<K::Value>> {
        let entry = {
            let entries = self.entries.lock().ok()?;
            Self::find(entries.get(&Self::bucket_of(key))?, key)?
        };
        let value = entry.value.lock().ok()?;
        value.clone()
    }

    /// The keys held, as their `Debug` forms, sorted.
    pub fn keys(&self) -> Vec<String> {
        let mut k: Vec<String> = self
            .entries
            .lock()
            .map(|s| {
                s.values()
                    .flatten()
                    .map(|(label, _)| label.clone())
                    .collect()
            })
            .unwrap_or_default();
        k.sort();
        k
    }

    /// Drop everything.
    pub fn clear(&self) {
        if let Ok(mut s) = self.entries.lock() {
            s.clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[derive(Debug, Hash, PartialEq, Eq)]
    struct Answer(u32);
    impl CacheKey for Answer {
        type Value = u64;
    }

    #[derive(Debug, Hash, PartialEq, Eq)]
    struct Other(u32);
    impl CacheKey for Other {
        type Value = f32;
    }

    #[test]
    fn cache_computes_once_across_threads() {
        let cache = ShapeCache::default();
        let calls = AtomicUsize::new(0);
        std::thread::scope(|s| {
            for _ in 0..8 {
                s.spawn(|| {
                    let v = cache
                        .get_or_try_insert(Answer(1), |k| {
                            calls.fetch_add(1, Ordering::SeqCst);
                            std::thread::sleep(std::time::Duration::from_millis(20));
                            Ok::<_, ()>(41 + u64::from(k.0))
                        })
                        .unwrap();
                    assert_eq!(*v, 42);
                });
            }
        });
        assert_eq!(calls.load(Ordering::SeqCst), 1);
        assert_eq!(cache.get(&Answer(1)).as_deref(), Some(&42));
        assert_eq!(cache.get(&Answer(2)), None);
    }

    #[test]
    fn keys_of_other_types_or_values_are_other_entries() {
        let cache = ShapeCache::default();
        let a = cache
            .get_or_try_insert(Answer(7), |_| Ok::<_, ()>(1))
            .unwrap();
        let b = cache
            .get_or_try_insert(Other(7), |_| Ok::<_, ()>(2.5))
            .unwrap();
        let c = cache
            .get_or_try_insert(Answer(8), |_| Ok::<_, ()>(3))
            .unwrap();
        assert_eq!((*a, *b, *c), (1, 2.5, 3));
        assert_eq!(cache.keys(), ["Answer(7)", "Answer(8)", "Other(7)"]);
        // Failures are not cached.
        assert_eq!(
            cache.get_or_try_insert(Answer(9), |_| Err::<u64, _>("no")),
            Err("no")
        );
        assert_eq!(
            *cache
                .get_or_try_insert(Answer(9), |_| Ok::<_, ()>(4))
                .unwrap(),
            4
        );
        assert_eq!(KeyF64(0.5), KeyF64(0.25 * 2.0), "a float key is its bits");
        assert_ne!(KeyF64(0.0), KeyF64(-0.0));
    }
}
