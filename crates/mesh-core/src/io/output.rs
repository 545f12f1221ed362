//! Where an output goes: decided before any work, written so that a failed or
//! interrupted write never damages what it replaces.
//!
//! A regular file (or a new one) is written to a temporary file beside it
//! and renamed into place, so readers see the old file or the whole new one.
//! That is right for regular files only: `-` means standard output; character
//! devices, FIFOs and sockets are written through (renaming onto `/dev/null`
//! would replace the device with a file); a symbolic link is followed to the
//! file it names, which is then replaced atomically (the link stays); a
//! directory is refused.

pub use crate::error::OutputProblem;
use crate::error::{MeshError, Result};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// How many symbolic links are followed before giving up (Linux's limit).
const MAX_LINK_HOPS: usize = 40;

/// The kind of thing an output path names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// `-`: standard output.
    Stdout,
    /// A character device, FIFO or socket: written through, never replaced.
    Stream,
    /// A regular file, existing or not: replaced atomically.
    File,
}

/// A checked output path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Output {
    /// The path as given (for messages).
    pub given: PathBuf,
    /// What is written: the given path with its symbolic links followed.
    pub target: PathBuf,
    /// How it is written.
    pub kind: OutputKind,
}

/// The writer an output's body writes to.
pub enum Sink {
    /// Standard output.
    Stdout(std::io::Stdout),
    /// A file, device or FIFO.
    File(std::fs::File),
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Sink::Stdout(s) => s.write(buf),
            Sink::File(f) => f.write(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Sink::Stdout(s) => s.flush(),
            Sink::File(f) => f.flush(),
        }
    }
}

impl Output {
    /// Check where `path` would be written, before any work is done.
    pub fn resolve(path: impl AsRef<Path>) -> Result<Output> {
        let given = path.as_ref().to_path_buf();
        let bad = |problem| MeshError::BadOutput {
            path: given.clone(),
            problem,
        };
        if given.as_os_str() == "-" {
            return Ok(Output {
                target: given.clone(),
                given,
                kind: OutputKind::Stdout,
            });
        }
        let mut target = given.clone();
        for _ in 0..MAX_LINK_HOPS {
            let meta = match std::fs::symlink_metadata(&target) {
                Ok(meta) => meta,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    check_parent(&target).map_err(bad)?;
                    return Ok(Output {
                        given,
                        target,
                        kind: OutputKind::File,
                    });
                }
                Err(source) => {
                    return Err(MeshError::Io {
                        path: given,
                        source,
                    });
                }
            };
            let file_type = meta.file_type();
            if file_type.is_symlink() {
                let link = std::fs::read_link(&target).map_err(|source| MeshError::Io {
                    path: given.clone(),
                    source,
                })?;
                target = match target.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
                continue;
            }
            let kind = if file_type.is_dir() {
                return Err(bad(OutputProblem::IsDirectory));
            } else if file_type.is_file() {
                OutputKind::File
            } else {
                OutputKind::Stream
            };
            return Ok(Output {
                given,
                target,
                kind,
            });
        }
        Err(bad(OutputProblem::LinkLoop))
    }

    /// Write `body` to the output: through to a stream, atomically to a file.
    pub fn write(
        &self,
        body: impl FnOnce(&mut BufWriter<Sink>) -> std::io::Result<()>,
    ) -> Result<()> {
        let io_err = |source| MeshError::Io {
            path: self.given.clone(),
            source,
        };
        let sink = match self.kind {
            OutputKind::File => return self.replace(body).map_err(io_err),
            OutputKind::Stdout => Sink::Stdout(std::io::stdout()),
            OutputKind::Stream => Sink::File(
                std::fs::OpenOptions::new()
                    .write(true)
                    .open(&self.target)
                    .map_err(io_err)?,
            ),
        };
        let mut w = BufWriter::new(sink);
        body(&mut w).and_then(|()| w.flush()).map_err(io_err)
    }

    /// Write a temporary file beside the target, then rename it onto the
    /// target; the temporary file is removed whatever fails.
    fn replace(
        &self,
        body: impl FnOnce(&mut BufWriter<Sink>) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let mut tmp_name = self.target.file_name().unwrap_or_default().to_os_string();
        tmp_name.push(format!(".tmp{}", std::process::id()));
        let tmp = self.target.with_file_name(tmp_name);
        // The replacement keeps the permissions of the file it replaces.
        let permissions = std::fs::metadata(&self.target)
            .ok()
            .map(|m| m.permissions());
        let written = std::fs::File::create(&tmp).and_then(|file| {
            if let Some(p) = permissions {
                file.set_permissions(p)?;
            }
            let mut w = BufWriter::new(Sink::File(file));
            body(&mut w)?;
            w.flush()?;
            if let Sink::File(file) = w.get_ref() {
                file.sync_all()?;
            }
            Ok(())
        });
        let renamed = written.and_then(|()| std::fs::rename(&tmp, &self.target));
        if renamed.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        renamed
    }
}

/// The directory that would hold a new file must exist.
fn check_parent(target: &Path) -> std::result::Result<(), OutputProblem> {
    let dir = match target.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    match std::fs::metadata(dir) {
        Ok(meta) if meta.is_dir() => Ok(()),
        Ok(_) => Err(OutputProblem::ParentNotDirectory(dir.to_path_buf())),
        Err(_) => Err(OutputProblem::MissingDirectory(dir.to_path_buf())),
    }
}

/// Write `body` to `path` as [`Output::resolve`] and [`Output::write`] do.
pub fn write_output(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<Sink>) -> std::io::Result<()>,
) -> Result<()> {
    Output::resolve(path)?.write(body)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("mesh-core-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn write_text(path: &Path, text: &str) -> Result<()> {
        write_output(path, |w| w.write_all(text.as_bytes()))
    }

    #[test]
    fn a_regular_file_is_replaced_and_no_temporary_file_stays() {
        let dir = scratch("regular");
        let file = dir.join("a.txt");
        write_text(&file, "old").unwrap();
        write_text(&file, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "new");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    }

    #[test]
    fn a_replaced_file_keeps_its_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = scratch("permissions");
        let file = dir.join("secret.txt");
        write_text(&file, "old").unwrap();
        std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o600)).unwrap();
        write_text(&file, "new").unwrap();
        let mode = std::fs::metadata(&file).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600);
    }

    #[test]
    fn a_failed_body_leaves_the_old_file_and_no_temporary_file() {
        let dir = scratch("failed");
        let file = dir.join("a.txt");
        write_text(&file, "old").unwrap();
        let err = write_output(&file, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(err.to_string().contains("disk full"), "{err}");
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "old");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    }

    #[test]
    fn a_symlink_is_followed_and_stays_a_link() {
        let dir = scratch("symlink");
        let file = dir.join("target.txt");
        write_text(&file, "old").unwrap();
        let link = dir.join("link.txt");
        std::os::unix::fs::symlink("target.txt", &link).unwrap();
        let out = Output::resolve(&link).unwrap();
        assert_eq!(out.target, file);
        write_text(&link, "through the link").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "through the link");
    }

    #[test]
    fn a_dangling_symlink_creates_the_file_it_names() {
        let dir = scratch("dangling");
        let link = dir.join("link.txt");
        std::os::unix::fs::symlink(dir.join("new.txt"), &link).unwrap();
        write_text(&link, "made").unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join("new.txt")).unwrap(),
            "made"
        );
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
    }

    #[test]
    fn a_link_loop_and_a_directory_are_refused_before_writing() {
        let dir = scratch("refused");
        std::os::unix::fs::symlink("b", dir.join("a")).unwrap();
        std::os::unix::fs::symlink("a", dir.join("b")).unwrap();
        let err = Output::resolve(dir.join("a")).unwrap_err();
        assert!(err.to_string().contains("symbolic links"), "{err}");
        let err = Output::resolve(&dir).unwrap_err();
        assert!(
            err.to_string().ends_with("is a directory, expected a file"),
            "{err}"
        );
        let err = Output::resolve(dir.join("no/such/file")).unwrap_err();
        assert!(err.to_string().contains("does not exist"), "{err}");
    }

    #[test]
    fn dev_null_is_written_through() {
        let out = Output::resolve("/dev/null").unwrap();
        assert_eq!(out.kind, OutputKind::Stream);
        out.write(|w| w.write_all(b"nothing")).unwrap();
        let meta = std::fs::metadata("/dev/null").unwrap();
        assert!(!meta.is_file(), "/dev/null became a regular file");
    }
}
