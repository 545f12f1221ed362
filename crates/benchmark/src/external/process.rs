//! The running program: its output streams read through pipes, each
//! keeping only its last [`CAPTURE_BYTES`], and its end (its exit, its own
//! time-out or its run's stop, the whole process group killed).

use mesh_core::Cancel;
use std::io::Read;
use std::process::Child;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Lines of standard error kept in a failure's message.
pub(super) const STDERR_LINES: usize = 5;
/// Characters of standard error kept at most.
pub(super) const STDERR_CHARS: usize = 600;

/// The last lines of a program's captured output, on one line (control
/// characters escaped), with a note when its start was not kept.
pub(super) fn last_lines(output: &Captured) -> String {
    let text = String::from_utf8_lossy(&output.tail);
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let kept = lines[lines.len().saturating_sub(STDERR_LINES)..].join(" | ");
    let chars: Vec<char> = kept.chars().collect();
    let kept = if chars.len() > STDERR_CHARS {
        let cut: String = chars[chars.len() - STDERR_CHARS..].iter().collect();
        format!("...{cut}")
    } else {
        kept
    };
    let kept = mesh_core::io::bounded(&kept, 4 * STDERR_CHARS);
    if output.truncated() {
        format!(
            "{kept} ({} bytes written, the last {} kept)",
            output.total,
            output.tail.len()
        )
    } else {
        kept
    }
}

/// Bytes of each of a program's output streams kept (the last ones): a
/// program that writes without end fills no disk and no memory.
pub const CAPTURE_BYTES: usize = 1 << 20;

/// What a program wrote to one stream: the last [`CAPTURE_BYTES`] and how
/// much in all.
#[derive(Clone, Debug, Default)]
pub(super) struct Captured {
    pub(super) tail: Vec<u8>,
    pub(super) total: u64,
}

impl Captured {
    pub(super) fn truncated(&self) -> bool {
        self.total > self.tail.len() as u64
    }
}

/// A stream of the program read in a thread of its own, keeping its end.
pub(super) struct Capture {
    kept: Arc<Mutex<Captured>>,
    done: std::sync::mpsc::Receiver<()>,
}

impl Capture {
    pub(super) fn start(mut stream: impl Read + Send + 'static) -> Self {
        let kept = Arc::new(Mutex::new(Captured::default()));
        let (tx, done) = std::sync::mpsc::channel();
        let into = kept.clone();
        std::thread::spawn(move || {
            let mut buf = vec![0u8; 64 * 1024];
            while let Ok(n) = stream.read(&mut buf) {
                if n == 0 {
                    break;
                }
                let mut k = into.lock().unwrap_or_else(|p| p.into_inner());
                k.total += n as u64;
                k.tail.extend_from_slice(&buf[..n]);
                if k.tail.len() > 2 * CAPTURE_BYTES {
                    let cut = k.tail.len() - CAPTURE_BYTES;
                    k.tail.drain(..cut);
                }
            }
            let _ = tx.send(());
        });
        Self { kept, done }
    }

    /// What was read: waits a little for the stream's end (a process that
    /// left the group may hold it open; it is not waited for).
    pub(super) fn finish(self) -> Captured {
        let _ = self.done.recv_timeout(Duration::from_millis(500));
        let mut k = self.kept.lock().unwrap_or_else(|p| p.into_inner()).clone();
        if k.tail.len() > CAPTURE_BYTES {
            let cut = k.tail.len() - CAPTURE_BYTES;
            k.tail.drain(..cut);
        }
        k
    }
}

/// How waiting for a program ended.
pub(super) enum Waited {
    /// It exited (or waiting failed).
    Exited(std::io::Result<std::process::ExitStatus>),
    /// Its own time-out passed; its group was killed.
    TimedOut,
    /// Its run was stopped (the sweep's time-out or interruption); its
    /// group was killed.
    Stopped(mesh_core::Stopped),
}

/// Wait for `child`; past `timeout`, or once `cancel` says stop, kill its
/// process group. Whatever is left of the group after the leader exits is
/// killed too.
pub(super) fn wait_or_kill(
    child: &mut Child,
    timeout: Option<Duration>,
    cancel: &Cancel,
) -> Waited {
    let start = Instant::now();
    let mut pause = Duration::from_millis(2);
    let group = nix::unistd::Pid::from_raw(child.id() as i32);
    let kill_group = || {
        let _ = nix::sys::signal::killpg(group, nix::sys::signal::Signal::SIGKILL);
    };
    loop {
        match child.try_wait() {
            Ok(Some(status)) => {
                kill_group();
                return Waited::Exited(Ok(status));
            }
            Ok(None) => {}
            Err(e) => {
                kill_group();
                return Waited::Exited(Err(e));
            }
        }
        if timeout.is_some_and(|t| start.elapsed() >= t) {
            kill_group();
            let _ = child.wait();
            return Waited::TimedOut;
        }
        if let Some(why) = cancel.stopped() {
            kill_group();
            let _ = child.wait();
            return Waited::Stopped(why);
        }
        std::thread::sleep(pause);
        pause = (pause * 2).min(Duration::from_millis(50));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn last_lines_keeps_the_end_on_one_line() {
        let captured = |text: &str| Captured {
            tail: text.as_bytes().to_vec(),
            total: text.len() as u64,
        };
        assert_eq!(
            last_lines(&captured("1\n2\n\n3\n4\n5\n6\n7\n")),
            "3 | 4 | 5 | 6 | 7"
        );
        assert_eq!(
            last_lines(&captured(&"x".repeat(1000))).chars().count(),
            STDERR_CHARS + 3
        );
        assert_eq!(last_lines(&Captured::default()), "");
        // An output of which only the end was kept says so.
        let cut = Captured {
            tail: b"last words\n".to_vec(),
            total: 680_000_000,
        };
        assert_eq!(
            last_lines(&cut),
            "last words (680000000 bytes written, the last 11 kept)"
        );
    }
}
