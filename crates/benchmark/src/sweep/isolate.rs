//! One method on one pair, isolated: in a thread of its own, so that a panic
//! is caught and a time-out can be given up on.

use crate::tables::Status;
use mesh_core::{Correspondence, MatchError, Matcher, Shape};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Name of the threads methods run in; their panics are recorded, not printed.
pub const METHOD_THREAD: &str = "method";

/// Keep the default panic report for every thread but the methods' own.
/// Call once per process, before the first run.
pub fn quiet_method_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if std::thread::current().name() != Some(METHOD_THREAD) {
                default(info);
            }
        }));
    });
}

/// How a run ended, before it is scored.
pub type Outcome = std::result::Result<Correspondence, (Status, String)>;

/// Run `matcher` on `(null, target)` in a thread named [`METHOD_THREAD`];
/// give up after `timeout` (the thread is then left to finish alone). Returns
/// the outcome and the seconds it took (the method's own report if it made
/// one, else this clock).
pub fn run_isolated(
    matcher: Arc<dyn Matcher>,
    null: Arc<Shape>,
    target: Arc<Shape>,
    timeout: Option<Duration>,
) -> (Outcome, f64) {
    let (tx, rx) = std::sync::mpsc::channel();
    let start = Instant::now();
    let spawned = std::thread::Builder::new()
        .name(METHOD_THREAD.into())
        .spawn(move || {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                matcher.correspond(&null, &target)
            }));
            let _ = tx.send(r);
        });
    if let Err(e) = spawned {
        return (
            Err((Status::Failed, format!("could not start a thread: {e}"))),
            0.0,
        );
    }
    let got = match timeout {
        Some(t) => rx
            .recv_timeout(t)
            .map_err(|e| matches!(e, std::sync::mpsc::RecvTimeoutError::Timeout)),
        None => rx.recv().map_err(|_| false),
    };
    let secs = start.elapsed().as_secs_f64();
    match got {
        Ok(Ok(Ok(c))) => {
            let secs = c.reported_seconds.unwrap_or(secs);
            (Ok(c), secs)
        }
        Ok(Ok(Err(e @ MatchError::TimedOut { .. }))) => {
            (Err((Status::Timeout, e.to_string())), secs)
        }
        Ok(Ok(Err(e))) => (Err((Status::Failed, e.to_string())), secs),
        Ok(Err(panic)) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            (Err((Status::Failed, format!("panicked: {msg}"))), secs)
        }
        Err(true) => (
            Err((
                Status::Timeout,
                format!(
                    "no answer within {:.1} s",
                    timeout.map_or(0.0, |t| t.as_secs_f64())
                ),
            )),
            secs,
        ),
        Err(false) => (
            Err((
                Status::Failed,
                "the method's thread ended without an answer".into(),
            )),
            secs,
        ),
    }
}

/// The longest time-out a pair may be given, in seconds (about 116 days):
/// beyond it a time-out is a typo, and `Duration` cannot hold every `f64`.
pub const MAX_PAIR_SECONDS: f64 = 1e7;

/// `seconds` as a pair's time-out, or why it cannot be one.
pub fn pair_seconds(seconds: f64) -> std::result::Result<Duration, String> {
    if seconds.is_nan() || seconds <= 0.0 {
        return Err(format!("{seconds} is not a positive number of seconds"));
    }
    if seconds > MAX_PAIR_SECONDS {
        return Err(format!(
            "{seconds:e} s is more than the largest time-out ({MAX_PAIR_SECONDS:e} s)"
        ));
    }
    Ok(Duration::from_secs_f64(seconds))
}
