//! The bookkeeping of a front that stops once its targets are final.

use mesh_core::{MeshError, Result};

/// The targets a truncated front still has to reach.
pub(crate) struct Pending {
    is_target: Vec<bool>,
    left: usize,
}

impl Pending {
    /// Track `targets` (none: never stop early).
    pub(crate) fn new(n: usize, targets: &[u32]) -> Result<Self> {
        Self::reuse(Vec::new(), n, targets)
    }

    /// [`Pending::new`] on the flags of an earlier front
    /// ([`Pending::recycle`]): all false, of length 0 or `n`.
    pub(crate) fn reuse(mut is_target: Vec<bool>, n: usize, targets: &[u32]) -> Result<Self> {
        if !targets.is_empty() && is_target.len() != n {
            is_target = vec![false; n];
        }
        let mut left = 0;
        for &t in targets {
            let slot = is_target
                .get_mut(t as usize)
                .ok_or(MeshError::InvalidParameter {
                    name: "targets",
                    reason: format!("vertex {t} out of range ({n} vertices)"),
                })?;
            if !*slot {
                *slot = true;
                left += 1;
            }
        }
        Ok(Self { is_target, left })
    }

    /// The flags back, all false again (the targets never reached cleared).
    pub(crate) fn recycle(mut self, targets: &[u32]) -> Vec<bool> {
        for &t in targets {
            if let Some(flag) = self.is_target.get_mut(t as usize) {
                *flag = false;
            }
        }
        self.is_target
    }

    /// Set the values of the vertices not `settled` to infinity: a front
    /// stopped early leaves only final values finite.
    pub(crate) fn forget_unsettled(out: &mut [f64], settled: &[bool]) {
        for (o, s) in out.iter_mut().zip(settled) {
            if !s {
                *o = f64::INFINITY;
            }
        }
    }

    /// `v` has its final value; true when it was the last target.
    #[inline]
    pub(crate) fn reached(&mut self, v: u32) -> bool {
        if let Some(t) = self.is_target.get_mut(v as usize)
            && *t
        {
            *t = false;
            self.left -= 1;
            return self.left == 0;
        }
        false
    }
}
