//! One method on one pair, isolated: in a thread of its own, so that a panic
//! is caught, and stopped through its [`Cancel`] at its time-out or when
//! the sweep is interrupted.

use crate::tables::Status;
use mesh_core::{Cancel, Correspondence, MatchError, Matcher, Shape, Stopped};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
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

/// How a run that returned no correspondence ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Unmatched {
    /// The method failed (an error or a panic), with its message.
    Failed(String),
    /// It ran out of its time, with what is known of its end.
    TimedOut(String),
    /// The sweep was interrupted: the run is not recorded, and a resume
    /// makes it again.
    Interrupted,
}

impl Unmatched {
    /// The record's status and message, or `None` for a run that is not
    /// recorded.
    pub fn recorded(self) -> Option<(Status, String)> {
        match self {
            Unmatched::Failed(m) => Some((Status::Failed, m)),
            Unmatched::TimedOut(m) => Some((Status::Timeout, m)),
            Unmatched::Interrupted => None,
        }
    }
}

/// How a run ended, before it is scored.
pub type Outcome = std::result::Result<Correspondence, Unmatched>;

/// How long a stopped run is waited for past its time-out before it is
/// given up on (its record then says its thread ran on).
pub const STOP_GRACE: Duration = Duration::from_secs(1);

/// Run `matcher` on `(null, target)` in a thread named [`METHOD_THREAD`],
/// stopped (through the [`Cancel`] it is handed) at `timeout` or when
/// `interrupt` is set. A run that has not stopped [`STOP_GRACE`] after
/// either is given up on, and its record says so. Returns the outcome and
/// the seconds it took (the method's own report if it made one, else this
/// clock).
pub fn run_isolated(
    matcher: Arc<dyn Matcher>,
    null: Arc<Shape>,
    target: Arc<Shape>,
    timeout: Option<Duration>,
    interrupt: Option<Arc<AtomicBool>>,
) -> (Outcome, f64) {
    let mut cancel = timeout.map_or_else(Cancel::never, Cancel::after);
    if let Some(flag) = &interrupt {
        cancel = cancel.or_when(flag.clone());
    }
    let (tx, rx) = std::sync::mpsc::channel();
    let start = Instant::now();
    let spawned = {
        let cancel = cancel.clone();
        std::thread::Builder::new()
            .name(METHOD_THREAD.into())
            .spawn(move || {
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    matcher.correspond(&null, &target, &cancel)
                }));
                let _ = tx.send(r);
            })
    };
    if let Err(e) = spawned {
        return (
            Err(Unmatched::Failed(format!("could not start a thread: {e}"))),
            0.0,
        );
    }
    // The answer, polled so that an interruption is seen at once; once
    // the run must stop, it has STOP_GRACE to do so.
    let mut stop_seen: Option<Instant> = None;
    let got = loop {
        match rx.recv_timeout(Duration::from_millis(20)) {
            Ok(r) => break Some(r),
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break None,
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
        }
        match (cancel.stopped(), stop_seen) {
            (Some(_), None) => stop_seen = Some(Instant::now()),
            (Some(_), Some(seen)) if seen.elapsed() >= STOP_GRACE => {
                let secs = start.elapsed().as_secs_f64();
                return (Err(given_up(cancel.stopped())), secs);
            }
            _ => {}
        }
    };
    let secs = start.elapsed().as_secs_f64();
    let Some(got) = got else {
        return (
            Err(Unmatched::Failed(
                "the method's thread ended without an answer".into(),
            )),
            secs,
        );
    };
    match got {
        // A time-out is a limit: an answer that came after it does not count.
        Ok(Ok(_)) if timeout.is_some_and(|t| secs > t.as_secs_f64()) => (
            Err(Unmatched::TimedOut(format!(
                "answered after {secs:.1} s, past its time-out of {:.1} s",
                timeout.map_or(0.0, |t| t.as_secs_f64())
            ))),
            secs,
        ),
        Ok(Ok(c)) => {
            let secs = c.reported_seconds.unwrap_or(secs);
            (Ok(c), secs)
        }
        Ok(Err(e)) => (Err(ended_by(e)), secs),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            (Err(Unmatched::Failed(format!("panicked: {msg}"))), secs)
        }
    }
}

/// A method's error as the end of its run.
fn ended_by(e: MatchError) -> Unmatched {
    match e.stopped() {
        Some(Stopped::Interrupted) => Unmatched::Interrupted,
        Some(Stopped::TimedOut { .. }) => Unmatched::TimedOut(e.to_string()),
        None if matches!(e, MatchError::TimedOut { .. }) => Unmatched::TimedOut(e.to_string()),
        None => Unmatched::Failed(e.to_string()),
    }
}

/// A run given up on [`STOP_GRACE`] after it had to stop.
fn given_up(why: Option<Stopped>) -> Unmatched {
    match why {
        Some(Stopped::Interrupted) | None => Unmatched::Interrupted,
        Some(Stopped::TimedOut { seconds }) => Unmatched::TimedOut(format!(
            "no answer within {seconds:.1} s, and it did not stop within {:.0} s after (its thread runs on)",
            STOP_GRACE.as_secs_f64()
        )),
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
