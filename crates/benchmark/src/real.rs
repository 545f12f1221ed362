//! Matchers scored on the surviving real SHREC'10 isometry pairs (the dog,
//! shape 0002, and the horse, shape 0003, at strengths 1 to 5), as the method
//! crates' real-data tests do: through the sweep executor, so each null is
//! prepared once by every method and shared by its pairs, as in a sweep.

use crate::sweep::{Method, Settings, Silent, Sweep};
use crate::{BenchError, EvalSamples, Result, Status};
use dataset::{Class, Dataset, PairKey};
use mesh_core::Matcher;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// One method on one pair.
#[derive(Clone, Debug)]
pub struct RealScore {
    /// The pair.
    pub pair: PairKey,
    /// Index of the method in the list given.
    pub method: usize,
    /// The error `D`.
    pub d: f64,
    /// Seconds the method took on the pair.
    pub seconds: f64,
    /// The method's diagnostics.
    pub diagnostics: Vec<(String, f64)>,
}

/// The ten isometry pairs, in order.
pub fn isometry_keys() -> Vec<PairKey> {
    [2u16, 3]
        .into_iter()
        .flat_map(|shape| {
            (1..=5).map(move |strength| PairKey {
                shape,
                class: Class::Isometry,
                strength,
            })
        })
        .collect()
}

/// The ground truth of the ten isometry pairs of the SHREC'10 directory
/// `shrec10`, by pair stem (`0002.isometry.1`): for oracles and diagnostics
/// that read the truth beside a method's map.
pub fn isometry_labels(shrec10: &Path) -> Result<HashMap<String, Vec<u32>>> {
    let data = Dataset::open(shrec10)?;
    isometry_keys()
        .into_iter()
        .map(|key| Ok((key.stem(), data.load(&key)?.labels)))
        .collect()
}

/// Score every method on the ten isometry pairs of the SHREC'10 directory
/// `shrec10`, in pair order then method order, leaving out `(method, pair)`
/// where `skip` says so. Pairs run one at a time, so that the seconds are
/// those of one pair alone. A run that fails is an error naming the method
/// and the pair.
pub fn isometry_pairs(
    shrec10: &Path,
    methods: &[Arc<dyn Matcher>],
    samples: EvalSamples,
    skip: impl Fn(usize, &PairKey) -> bool + Sync,
) -> Result<Vec<RealScore>> {
    let data = Dataset::open(shrec10)?;
    // Records are named by index: two variants of one method share a name.
    let entries: Vec<Method> = methods
        .iter()
        .enumerate()
        .map(|(i, m)| Method {
            name: i.to_string(),
            params: m.name().to_string(),
            matcher: m.clone(),
            timeout: None,
        })
        .collect();
    let keys = isometry_keys();
    let settings = Settings {
        eval_samples: samples,
        pairs_at_once: 1,
        ..Settings::default()
    };
    let records = Sweep::new(&data, &entries, keys.clone())
        .settings(settings)
        .skip(skip)
        .run(&Silent)?;
    let mut out = Vec::with_capacity(records.len());
    for r in records {
        let method: usize = r.method.parse().map_err(|_| BenchError::RunFailed {
            method: r.method.clone(),
            pair: r.pair.clone(),
            message: "a record of a method not in the list".into(),
        })?;
        let name = methods[method].name();
        let (Status::Ok, Some(score), Some(pair)) = (r.status, r.score.as_ref(), r.key()) else {
            return Err(BenchError::RunFailed {
                method: name.to_string(),
                pair: r.pair.clone(),
                message: r.message.clone().unwrap_or_else(|| "no score".into()),
            });
        };
        out.push(RealScore {
            pair,
            method,
            d: score.d,
            seconds: r.seconds,
            diagnostics: r.diagnostics,
        });
    }
    let position = |k: &PairKey| keys.iter().position(|p| p == k);
    out.sort_by_key(|s| (position(&s.pair), s.method));
    Ok(out)
}
