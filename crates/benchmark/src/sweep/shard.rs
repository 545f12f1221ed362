//! Shards of a sweep: the (method, pair) runs split into `N` parts by a
//! stable hash of their names, so that `N` processes (a Slurm job array, a
//! Snakemake workflow) share a sweep without talking to each other, and
//! adding a method or a pair moves no other run to another shard.

use crate::error::BenchError;
use std::fmt;
use std::str::FromStr;

/// Shard `index` of `count` (1-based, as `--shard 2/3`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// Shard `index` of `count`; `1 <= index <= count`.
    pub fn new(index: usize, count: usize) -> Result<Self, BenchError> {
        if count == 0 || index == 0 || index > count {
            return Err(BenchError::InvalidShard {
                given: format!("{index}/{count}"),
                reason: "the shard must be I/N with 1 <= I <= N".into(),
            });
        }
        Ok(Self { index, count })
    }

    /// The shard's number, 1-based.
    pub fn index(&self) -> usize {
        self.index
    }

    /// How many shards there are.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The shard (1-based) that owns the run of `method` on `pair` among
    /// `count` shards.
    pub fn of(method: &str, pair: &str, count: usize) -> usize {
        (run_hash(method, pair) % count.max(1) as u64) as usize + 1
    }

    /// Whether this shard runs `method` on `pair`.
    pub fn owns(&self, method: &str, pair: &str) -> bool {
        Self::of(method, pair, self.count) == self.index
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = BenchError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |reason: &str| BenchError::InvalidShard {
            given: s.to_string(),
            reason: reason.to_string(),
        };
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| bad("expected I/N, for example 2/3"))?;
        let number = |t: &str| {
            t.trim()
                .parse::<usize>()
                .map_err(|_| bad("I and N must be whole numbers"))
        };
        Self::new(number(i)?, number(n)?).map_err(|_| bad("expected 1 <= I <= N"))
    }
}

/// The run's hash: FNV-1a of `method`, a zero byte and `pair`.
fn run_hash(method: &str, pair: &str) -> u64 {
    fnv1a(method.bytes().chain(std::iter::once(0)).chain(pair.bytes()))
}

/// FNV-1a, 64 bits: fixed here, so a run's shard never changes with a
/// compiler's or a crate's hasher.
fn fnv1a(bytes: impl Iterator<Item = u8>) -> u64 {
    let mut hash = Fnv1a::new();
    for b in bytes {
        hash.write(&[b]);
    }
    hash.finish()
}

/// The FNV-1a hash, 64 bits, fed in pieces.
pub(crate) struct Fnv1a(u64);

impl Fnv1a {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0100_0000_01b3;

    pub(crate) fn new() -> Self {
        Self(Self::OFFSET)
    }

    pub(crate) fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(Self::PRIME);
        }
    }

    pub(crate) fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_run_has_exactly_one_shard_and_the_split_is_even() {
        let methods = ["sm1", "sm2", "lb1", "lb2", "gmds", "fm"];
        let pairs: Vec<String> = (1..=3)
            .flat_map(|s| {
                ["isometry", "topology", "holes", "noise", "sampling"]
                    .into_iter()
                    .flat_map(move |c| (1..=5).map(move |k| format!("{s:04}.{c}.{k}")))
            })
            .collect();
        let shards: Vec<Shard> = (1..=3).map(|i| Shard::new(i, 3).unwrap()).collect();
        let mut sizes = [0usize; 3];
        for m in methods {
            for p in &pairs {
                let owners: Vec<usize> = shards
                    .iter()
                    .filter(|s| s.owns(m, p))
                    .map(|s| s.index())
                    .collect();
                assert_eq!(owners.len(), 1, "{m} {p}");
                sizes[owners[0] - 1] += 1;
            }
        }
        // 450 runs: each shard within 20% of a third.
        for s in sizes {
            assert!((120..=180).contains(&s), "{sizes:?}");
        }
    }

    #[test]
    fn the_hash_is_fnv_1a_so_shards_do_not_move_between_versions() {
        // Published FNV-1a test vectors.
        assert_eq!(fnv1a("".bytes()), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a("a".bytes()), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a("foobar".bytes()), 0x8594_4171_f739_67e8);
        assert_eq!(
            run_hash("sm1", "0001.isometry.1"),
            fnv1a("sm1\u{0}0001.isometry.1".bytes())
        );
    }

    #[test]
    fn shards_parse_as_i_of_n_and_bad_ones_are_refused() {
        assert_eq!("2/3".parse::<Shard>().unwrap(), Shard::new(2, 3).unwrap());
        assert_eq!("2/3".parse::<Shard>().unwrap().to_string(), "2/3");
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "-1/2", ""] {
            assert!(
                matches!(bad.parse::<Shard>(), Err(BenchError::InvalidShard { .. })),
                "{bad}"
            );
        }
    }
}
