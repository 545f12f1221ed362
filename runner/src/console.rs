//! What the user sees: standard output whose write errors are returned (a
//! closed pipe ends the command quietly, any other failure is one line and
//! exit 2) and notes on standard error that never fail the command.

use std::io::Write;

/// Standard output could not be written.
#[derive(Debug)]
pub struct StdoutError(pub std::io::Error);

impl std::fmt::Display for StdoutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "standard output: {}", self.0)
    }
}

impl std::error::Error for StdoutError {}

/// Write `text` and a newline to standard output, flushed.
pub fn print_line(text: &str) -> Result<(), StdoutError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.write_all(b"\n"))
        .and_then(|()| out.flush())
        .map_err(StdoutError)
}

/// `println!` that returns write errors: `say!(...)?`.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::console::print_line(&format!($($arg)*))
    };
}
pub(crate) use say;

/// `eprintln!` that ignores a closed or full standard error: a note is not
/// worth failing a command for.
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}
pub(crate) use note;

/// Whether `e` is standard output closed by its reader (`| head`, `| true`):
/// then the command ends quietly, as Unix tools do.
pub fn is_closed_stdout(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        let io = if let Some(StdoutError(io)) = cause.downcast_ref::<StdoutError>() {
            Some(io)
        } else if let Some(mesh_core::MeshError::Io { path, source }) =
            cause.downcast_ref::<mesh_core::MeshError>()
        {
            (path.as_os_str() == "-").then_some(source)
        } else {
            None
        };
        io.is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The exit code of a command ended by a closed standard output: a shell's
/// code for a process ended by SIGPIPE (128 + 13).
pub const CLOSED_STDOUT_EXIT: u8 = 141;
