//! When a run must stop: a deadline (its time-out), a stop asked from
//! outside (a signal to the runner), or both. A [`Cancel`] is handed to
//! [`Matcher::correspond`](crate::Matcher::correspond) and checked in every
//! method's long loops (Lanczos iterations, EM, ZoomOut rounds, the branch
//! and bound, fast marching), so that a run past its time-out stops within
//! a fraction of a second and frees its cores.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Why a run stopped before its end.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum Stopped {
    /// Its deadline passed.
    #[error("stopped at its time-out of {seconds:.1} s")]
    TimedOut {
        /// The time-out, in seconds.
        seconds: f64,
    },
    /// It was asked to stop (the sweep was interrupted).
    #[error("stopped: the sweep was interrupted")]
    Interrupted,
}

/// A run's stop condition; cheap to clone and to check (an atomic load and,
/// with a deadline, a clock read). The default never stops.
#[derive(Clone, Debug, Default)]
pub struct Cancel {
    deadline: Option<(Instant, Duration)>,
    stop: Option<Arc<AtomicBool>>,
}

impl Cancel {
    /// Never stops.
    pub fn never() -> Self {
        Self::default()
    }

    /// Stops `timeout` from now.
    pub fn after(timeout: Duration) -> Self {
        Self {
            deadline: Some((Instant::now() + timeout, timeout)),
            stop: None,
        }
    }

    /// This condition, or `flag` set (by a signal handler, another thread).
    pub fn or_when(mut self, flag: Arc<AtomicBool>) -> Self {
        self.stop = Some(flag);
        self
    }

    /// Why the run must stop now, if it must.
    pub fn stopped(&self) -> Option<Stopped> {
        if self
            .stop
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
        {
            return Some(Stopped::Interrupted);
        }
        match self.deadline {
            Some((at, timeout)) if Instant::now() >= at => Some(Stopped::TimedOut {
                seconds: timeout.as_secs_f64(),
            }),
            _ => None,
        }
    }

    /// `Err` with the reason once the run must stop: `cancel.check()?` in a
    /// loop.
    pub fn check(&self) -> Result<(), Stopped> {
        self.stopped().map_or(Ok(()), Err)
    }

    /// The time left before the deadline (`None`: no deadline).
    pub fn remaining(&self) -> Option<Duration> {
        self.deadline
            .map(|(at, _)| at.saturating_duration_since(Instant::now()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_deadline_and_a_flag_stop_a_run() {
        assert_eq!(Cancel::never().check(), Ok(()));
        let soon = Cancel::after(Duration::from_millis(20));
        assert_eq!(soon.check(), Ok(()));
        std::thread::sleep(Duration::from_millis(30));
        assert!(matches!(soon.check(), Err(Stopped::TimedOut { .. })));
        let flag = Arc::new(AtomicBool::new(false));
        let c = Cancel::never().or_when(flag.clone());
        assert_eq!(c.check(), Ok(()));
        flag.store(true, Ordering::Relaxed);
        assert_eq!(c.check(), Err(Stopped::Interrupted));
    }
}
