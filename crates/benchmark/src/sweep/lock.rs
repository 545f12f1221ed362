//! One sweep at a time in an output directory: a lock file naming its
//! holder (pid, host, shard). Shards of one sweep (`I/N`, the same `N`) may
//! share a directory; anything else is refused with the holder's name. A
//! lock whose process is gone (same host, no such pid) is stale and taken
//! over, so a killed sweep never blocks its `--resume`.

use super::Shard;
use crate::error::{BenchError, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The lock files' name prefix in an output directory.
const PREFIX: &str = ".lock";

/// Who holds a lock, as its file says.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
struct Holder {
    pid: u32,
    host: String,
    /// `I/N`, or `None` for a whole sweep.
    shard: Option<String>,
}

impl Holder {
    fn describe(&self) -> String {
        let shard = self
            .shard
            .as_ref()
            .map_or(String::new(), |s| format!(", shard {s}"));
        format!("pid {} on {}{shard}", self.pid, self.host)
    }

    /// The shard count of a shard's lock.
    fn shard_count(&self) -> Option<usize> {
        let shard: Shard = self.shard.as_ref()?.parse().ok()?;
        Some(shard.count())
    }

    /// Whether the process is known to be gone: on this host, no such pid.
    fn is_stale(&self) -> bool {
        self.host == host_name() && !Path::new(&format!("/proc/{}", self.pid)).exists()
    }

    /// Whether two holders may share a directory: shards of one sweep.
    fn compatible(&self, other: &Holder) -> bool {
        matches!((self.shard_count(), other.shard_count()), (Some(a), Some(b)) if a == b)
    }
}

/// This machine's name (`/proc/sys/kernel/hostname`, else `$HOSTNAME`).
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown-host".into())
}

/// A held lock; dropping it removes its file.
#[derive(Debug)]
pub struct SweepLock {
    path: PathBuf,
}

impl SweepLock {
    /// Take the lock of `dir` (created if needed) for a whole sweep
    /// (`shard` `None`) or for one shard.
    pub fn acquire(dir: &Path, shard: Option<Shard>) -> Result<SweepLock> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| BenchError::Mesh(mesh_core::MeshError::Io { path, source })
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let me = Holder {
            pid: std::process::id(),
            host: host_name(),
            shard: shard.map(|s| s.to_string()),
        };
        let name = match shard {
            None => PREFIX.to_string(),
            Some(s) => format!("{PREFIX}.shard-{}-of-{}", s.index(), s.count()),
        };
        let path = dir.join(name);
        let text = serde_json::to_string(&me).unwrap_or_default() + "\n";
        // Our own file first (at most one stale predecessor removed), then
        // every other lock checked: two sweeps starting together both see
        // each other and both refuse, never both proceed.
        let mut created = false;
        for _ in 0..2 {
            match create_new(&path, &text) {
                Ok(()) => {
                    created = true;
                    break;
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = read_holder(&path);
                    match holder {
                        Some(h) if !h.is_stale() => {
                            return Err(locked(dir, &path, &h));
                        }
                        _ => {
                            let _ = std::fs::remove_file(&path);
                        }
                    }
                }
                Err(e) => return Err(io(&path)(e)),
            }
        }
        if !created {
            return Err(locked(dir, &path, &read_holder(&path).unwrap_or(me)));
        }
        let lock = SweepLock { path };
        for other in other_locks(dir, &lock.path) {
            match read_holder(&other) {
                Some(h) if h.is_stale() => {
                    let _ = std::fs::remove_file(&other);
                }
                Some(h) if me.compatible(&h) => {}
                // A lock being written (unreadable for an instant) counts as held.
                Some(h) => return Err(locked(dir, &other, &h)),
                None if other.exists() => {
                    return Err(locked(
                        dir,
                        &other,
                        &Holder {
                            pid: 0,
                            host: "an unreadable lock file".into(),
                            shard: None,
                        },
                    ));
                }
                None => {}
            }
        }
        Ok(lock)
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for SweepLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

fn locked(dir: &Path, lock: &Path, holder: &Holder) -> BenchError {
    BenchError::Locked {
        dir: dir.to_path_buf(),
        lock: lock.to_path_buf(),
        holder: holder.describe(),
    }
}

/// Write `text` into a file that must not exist yet.
fn create_new(path: &Path, text: &str) -> std::io::Result<()> {
    use std::io::Write;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)?;
    f.write_all(text.as_bytes())?;
    f.sync_all()
}

fn read_holder(path: &Path) -> Option<Holder> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(text.trim()).ok()
}

/// The lock files of `dir` other than `mine`.
fn other_locks(dir: &Path, mine: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p != mine)
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n == PREFIX || n.starts_with(&format!("{PREFIX}.shard-")))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sweep-lock-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn shard(s: &str) -> Option<Shard> {
        Some(s.parse().unwrap())
    }

    #[test]
    fn a_second_sweep_is_refused_with_the_holder_named_and_let_in_after() {
        let dir = scratch("second");
        let first = SweepLock::acquire(&dir, None).unwrap();
        let err = SweepLock::acquire(&dir, None).unwrap_err().to_string();
        let pid = std::process::id().to_string();
        assert!(err.contains("another sweep is writing here"), "{err}");
        assert!(err.contains(&format!("pid {pid} on ")), "{err}");
        assert!(SweepLock::acquire(&dir, shard("1/2")).is_err());
        drop(first);
        assert!(!dir.join(PREFIX).exists());
        SweepLock::acquire(&dir, None).unwrap();
    }

    #[test]
    fn shards_of_one_sweep_share_a_directory_and_no_other_sweep_does() {
        let dir = scratch("shards");
        let one = SweepLock::acquire(&dir, shard("1/3")).unwrap();
        let two = SweepLock::acquire(&dir, shard("2/3")).unwrap();
        assert!(
            SweepLock::acquire(&dir, shard("2/3")).is_err(),
            "a shard twice"
        );
        assert!(
            SweepLock::acquire(&dir, shard("1/4")).is_err(),
            "another split"
        );
        assert!(SweepLock::acquire(&dir, None).is_err(), "a whole sweep");
        drop((one, two));
        SweepLock::acquire(&dir, None).unwrap();
    }

    #[test]
    fn a_lock_of_a_process_that_is_gone_is_taken_over() {
        let dir = scratch("stale");
        std::fs::create_dir_all(&dir).unwrap();
        // A pid above Linux's largest (4194304) names no process.
        let gone = Holder {
            pid: 4_194_305,
            host: host_name(),
            shard: None,
        };
        let text = serde_json::to_string(&gone).unwrap();
        std::fs::write(dir.join(PREFIX), &text).unwrap();
        let lock = SweepLock::acquire(&dir, None).unwrap();
        let now = read_holder(lock.path()).unwrap();
        assert_eq!(now.pid, std::process::id());
        // Held on another host it is not known to be stale: refused.
        drop(lock);
        let elsewhere = Holder {
            host: "another-host".into(),
            ..gone
        };
        std::fs::write(dir.join(PREFIX), serde_json::to_string(&elsewhere).unwrap()).unwrap();
        let err = SweepLock::acquire(&dir, None).unwrap_err().to_string();
        assert!(
            err.contains("on another-host") && err.contains("if that process is gone"),
            "{err}"
        );
    }
}
