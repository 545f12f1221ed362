//! Methods that are programs: any executable (a Python script, a MATLAB
//! batch call, a C++ binary) run once per pair behind the [`Matcher`] trait,
//! so it is swept, scored and tabulated like a built-in method.
//!
//! For each pair the program gets, in a private temporary directory, the two
//! meshes only (`null.EXT` and `target.EXT` in the format it asks for; never a
//! label or symmetry file, and no name that tells the pair) and a path to
//! write its map to; its command line names them with the placeholders
//! `{null}`, `{target}` and `{out}` (and `{cache}`, the project's cache
//! directory, where `scripts/external/setup.sh` makes environments). It runs
//! in a process group of its own, with standard input closed; past its
//! time-out the whole group is killed. A non-zero exit, a missing or
//! malformed map, or a map that does not fit the meshes fails the run with
//! the last lines of the program's standard error. The run's time is the
//! process's wall time.

use crate::mapfile::{MapFormat, read_map_file};
use mesh_core::{Cancel, Correspondence, Density, MatchError, Matcher, Shape};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

mod process;
pub use process::CAPTURE_BYTES;
use process::{Capture, Waited, last_lines, wait_or_kill};

/// The mesh file format a program reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshFormat {
    /// Object File Format (the default).
    #[default]
    Off,
    /// Wavefront OBJ.
    Obj,
    /// Stanford PLY (binary little-endian, as mesh-core writes it).
    Ply,
}

impl MeshFormat {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            MeshFormat::Off => "off",
            MeshFormat::Obj => "obj",
            MeshFormat::Ply => "ply",
        }
    }
}

/// Whether a program's map covers every vertex of `Y` or a few points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DeclaredDensity {
    /// One point of `X` per vertex of `Y`.
    Dense,
    /// A few pairs.
    Sparse,
}

/// An external method, as a methods file describes it (every field but
/// `command` and `density` optional; unknown fields are refused).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExternalSpec {
    /// The program and its arguments, with placeholders.
    pub command: Vec<String>,
    /// Dense or sparse output.
    pub density: DeclaredDensity,
    /// Format of the meshes given to it (default OFF).
    #[serde(default)]
    pub format: MeshFormat,
    /// Format of the map it writes (default: its header line, else read by
    /// points per line; see [`crate::mapfile`]).
    #[serde(default)]
    pub map_format: Option<MapFormat>,
    /// Seconds it may run on one pair (default: the sweep's `--pair-timeout`,
    /// else no limit).
    #[serde(default)]
    pub timeout: Option<f64>,
    /// Environment variables set for it (placeholders expanded).
    #[serde(default)]
    pub env: BTreeMap<String, String>,
    /// Directory it runs in (default: the runner's).
    #[serde(default)]
    pub workdir: Option<PathBuf>,
}

/// What went wrong with an external method.
#[derive(Debug, thiserror::Error)]
pub enum ExternalError {
    /// The description is unusable.
    #[error("invalid `{field}`: {reason}")]
    Spec {
        /// The field.
        field: &'static str,
        /// Why.
        reason: String,
    },
    /// Its working files could not be made.
    #[error("{}: {source}", path.display())]
    Workspace {
        /// The file or directory.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The program could not be started.
    #[error("`{program}` could not be started: {source}")]
    Spawn {
        /// The program.
        program: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// The program exited with an error.
    #[error("`{program}` {status}{}", tail(stderr))]
    Exit {
        /// The program.
        program: String,
        /// How it ended (`exited with code 1`, `was killed by signal 9`).
        status: String,
        /// The last lines of its standard error.
        stderr: String,
    },
    /// The program exited successfully but its map is missing or unusable.
    #[error("`{program}` exited without a usable map: {reason}{}", tail(stderr))]
    Map {
        /// The program.
        program: String,
        /// What is wrong with the map.
        reason: String,
        /// The last lines of its standard error.
        stderr: String,
    },
}

/// `; stderr: ...` if there is any.
fn tail(stderr: &str) -> String {
    if stderr.is_empty() {
        String::new()
    } else {
        format!("; stderr: {stderr}")
    }
}

/// A program as a [`Matcher`].
#[derive(Debug)]
pub struct ExternalMatcher {
    name: String,
    spec: ExternalSpec,
    vars: Vec<(String, String)>,
}

/// Placeholders every command has.
const PAIR_PLACEHOLDERS: [&str; 3] = ["null", "target", "out"];

/// Runs started by this process, to name their directories.
static RUNS: AtomicUsize = AtomicUsize::new(0);

impl ExternalMatcher {
    /// The method `name` described by `spec`; `vars` are the placeholders
    /// beyond `{null}`, `{target}` and `{out}` (such as `cache`). The command
    /// must name the three (unknown placeholders are refused), the time-out
    /// must be positive.
    pub fn new(
        name: &str,
        spec: ExternalSpec,
        vars: &[(&str, &Path)],
    ) -> Result<Self, ExternalError> {
        let spec_err = |field, reason: String| ExternalError::Spec { field, reason };
        if spec.command.is_empty() || spec.command[0].trim().is_empty() {
            return Err(spec_err("command", "no program given".into()));
        }
        if let Some(t) = spec.timeout {
            crate::sweep::pair_seconds(t).map_err(|reason| spec_err("timeout", reason))?;
        }
        let vars: Vec<(String, String)> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.display().to_string()))
            .collect();
        let known: Vec<&str> = PAIR_PLACEHOLDERS
            .iter()
            .copied()
            .chain(vars.iter().map(|(k, _)| k.as_str()))
            .collect();
        for (field, text) in spec
            .command
            .iter()
            .map(|a| ("command", a))
            .chain(spec.env.values().map(|v| ("env", v)))
        {
            for p in placeholders(text) {
                if !known.contains(&p) {
                    return Err(spec_err(
                        field,
                        format!(
                            "unknown placeholder `{{{p}}}` (known: {})",
                            known
                                .iter()
                                .map(|k| format!("{{{k}}}"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    ));
                }
            }
        }
        for p in PAIR_PLACEHOLDERS {
            if !spec.command.iter().any(|a| placeholders(a).contains(&p)) {
                return Err(spec_err(
                    "command",
                    format!("the command does not name `{{{p}}}`"),
                ));
            }
        }
        let matcher = Self {
            name: name.to_string(),
            spec,
            vars,
        };
        let program = matcher.expand(&matcher.spec.command[0], &[]);
        if !matcher.program_exists(&program) {
            return Err(spec_err(
                "command",
                format!("no program `{program}` (a path, or a name on PATH)"),
            ));
        }
        Ok(matcher)
    }

    /// Whether `program` names an executable file: a path (relative to the
    /// working directory it will run in) or a name found on its `PATH`.
    fn program_exists(&self, program: &str) -> bool {
        use std::os::unix::fs::PermissionsExt;
        let executable = |p: &Path| {
            std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        };
        if program.contains('/') {
            let path = Path::new(program);
            return match &self.spec.workdir {
                Some(w) if path.is_relative() => executable(&w.join(path)),
                _ => executable(path),
            };
        }
        let search = self
            .spec
            .env
            .get("PATH")
            .cloned()
            .or_else(|| std::env::var("PATH").ok())
            .unwrap_or_default();
        std::env::split_paths(&search).any(|dir| executable(&dir.join(program)))
    }

    /// The description.
    pub fn spec(&self) -> &ExternalSpec {
        &self.spec
    }

    /// `text` with every placeholder replaced.
    fn expand(&self, text: &str, pair: &[(&str, String)]) -> String {
        let mut s = text.to_string();
        for (k, v) in pair
            .iter()
            .map(|(k, v)| (*k, v.as_str()))
            .chain(self.vars.iter().map(|(k, v)| (k.as_str(), v.as_str())))
        {
            s = s.replace(&format!("{{{k}}}"), v);
        }
        s
    }

    /// Run the program on the meshes in `dir`; the map's correspondence and
    /// the process's wall time.
    fn run_in(
        &self,
        dir: &Path,
        null: &Shape,
        target: &Shape,
        cancel: &Cancel,
    ) -> Result<Correspondence, MatchError> {
        let ext = self.spec.format.extension();
        let x_path = dir.join(format!("null.{ext}"));
        let y_path = dir.join(format!("target.{ext}"));
        let out_path = dir.join("map.txt");
        mesh_core::io::write_mesh(null.mesh(), &x_path)?;
        mesh_core::io::write_mesh(target.mesh(), &y_path)?;
        let pair = [
            ("null", x_path.display().to_string()),
            ("target", y_path.display().to_string()),
            ("out", out_path.display().to_string()),
        ];
        let args: Vec<String> = self
            .spec
            .command
            .iter()
            .map(|a| self.expand(a, &pair))
            .collect();
        let program = args[0].clone();
        let workspace = |path: &Path| {
            let path = path.to_path_buf();
            move |source| ExternalError::Workspace { path, source }
        };
        let mut cmd = Command::new(&program);
        cmd.args(&args[1..])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        for (k, v) in &self.spec.env {
            cmd.env(k, self.expand(v, &pair));
        }
        if let Some(w) = &self.spec.workdir {
            cmd.current_dir(w);
        }
        std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
        let start = Instant::now();
        let mut child = cmd.spawn().map_err(|source| ExternalError::Spawn {
            program: program.clone(),
            source,
        })?;
        let stdout = child.stdout.take().map(Capture::start);
        let stderr = child.stderr.take().map(Capture::start);
        let status = wait_or_kill(
            &mut child,
            self.spec.timeout.map(Duration::from_secs_f64),
            cancel,
        );
        let wall = start.elapsed().as_secs_f64();
        let stdout = stdout.map(Capture::finish).unwrap_or_default();
        let stderr = stderr.map(Capture::finish).unwrap_or_default();
        let status = match status {
            Waited::Exited(status) => status.map_err(workspace(dir))?,
            Waited::TimedOut => {
                return Err(MatchError::TimedOut {
                    seconds: self.spec.timeout.unwrap_or(wall),
                });
            }
            Waited::Stopped(why) => return Err(MatchError::Stopped(why)),
        };
        if !status.success() {
            let how = match (
                status.code(),
                std::os::unix::process::ExitStatusExt::signal(&status),
            ) {
                (Some(code), _) => format!("exited with code {code}"),
                (None, Some(sig)) => format!("was killed by signal {sig}"),
                (None, None) => format!("ended with {status}"),
            };
            return Err(ExternalError::Exit {
                program,
                status: how,
                stderr: last_lines(&stderr),
            }
            .into_match());
        }
        let map_error = |reason: String| {
            ExternalError::Map {
                program: program.clone(),
                reason,
                stderr: last_lines(&stderr),
            }
            .into_match()
        };
        if !out_path.exists() {
            return Err(map_error("it wrote no map to {out}".into()));
        }
        let in_map = |e: crate::BenchError| match e {
            crate::BenchError::Parse { line, reason, .. } => {
                map_error(format!("line {line} of the map: {reason}"))
            }
            other => map_error(other.to_string()),
        };
        let map = read_map_file(&out_path, self.spec.map_format).map_err(in_map)?;
        map.check(target.mesh(), null.mesh()).map_err(in_map)?;
        let mut c = map.correspondence;
        match (self.spec.density, c.density) {
            (DeclaredDensity::Sparse, _) => c.density = Density::Sparse,
            (DeclaredDensity::Dense, Density::Sparse) => {
                return Err(map_error(
                    "it is declared dense but wrote a sparse map".into(),
                ));
            }
            (DeclaredDensity::Dense, Density::Dense) => {}
        }
        c.reported_seconds = Some(wall);
        Ok(c.with_diagnostic("process_seconds", wall)
            .with_diagnostic("stdout_bytes", stdout.total as f64)
            .with_diagnostic("stderr_bytes", stderr.total as f64)
            .with_diagnostic(
                "output_truncated",
                f64::from(u8::from(stdout.truncated() || stderr.truncated())),
            ))
    }
}

impl ExternalError {
    fn into_match(self) -> MatchError {
        MatchError::Method(Box::new(self))
    }
}

impl From<ExternalError> for MatchError {
    fn from(e: ExternalError) -> Self {
        e.into_match()
    }
}

/// The placeholders `{name}` in `text`.
fn placeholders(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find('{') {
        let after = &rest[open + 1..];
        let Some(close) = after.find('}') else { break };
        out.push(&after[..close]);
        rest = &after[close + 1..];
    }
    out
}

/// A private directory for one run, removed when dropped.
struct RunDir(PathBuf);

impl RunDir {
    fn new() -> Result<Self, ExternalError> {
        let run = RUNS.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("shrec10-external-{}-{run}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir(&path).map_err(|source| ExternalError::Workspace {
            path: path.clone(),
            source,
        })?;
        Ok(Self(path))
    }
}

impl Drop for RunDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

impl Matcher for ExternalMatcher {
    fn name(&self) -> &str {
        &self.name
    }

    fn density(&self) -> Density {
        match self.spec.density {
            DeclaredDensity::Dense => Density::Dense,
            DeclaredDensity::Sparse => Density::Sparse,
        }
    }

    fn correspond(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        let dir = RunDir::new()?;
        self.run_in(&dir.0, null, target, cancel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(command: &[&str]) -> ExternalSpec {
        ExternalSpec {
            command: command.iter().map(|s| s.to_string()).collect(),
            density: DeclaredDensity::Dense,
            format: MeshFormat::Off,
            map_format: None,
            timeout: None,
            env: BTreeMap::new(),
            workdir: None,
        }
    }

    #[test]
    fn placeholders_are_found_and_checked() {
        assert_eq!(placeholders("a{null}b{out}"), vec!["null", "out"]);
        assert!(placeholders("{unclosed").is_empty());
        let ok = ExternalMatcher::new(
            "m",
            spec(&["{cache}/sh", "{null}", "{target}", "{out}"]),
            &[("cache", Path::new("/bin"))],
        )
        .unwrap();
        assert_eq!(
            ok.expand("{cache}/x {out}", &[("out", "o".into())]),
            "/bin/x o"
        );
        for (command, what) in [
            (vec![], "no program"),
            (vec!["p", "{null}", "{target}"], "`{out}`"),
            (
                vec!["p", "{null}", "{target}", "{out}", "{pair}"],
                "`{pair}`",
            ),
            (
                vec!["no-such-program-here", "{null}", "{target}", "{out}"],
                "no program `no-such-program-here`",
            ),
            (
                vec!["/no/such/sh", "{null}", "{target}", "{out}"],
                "no program `/no/such/sh`",
            ),
        ] {
            let e = ExternalMatcher::new("m", spec(&command), &[])
                .unwrap_err()
                .to_string();
            assert!(e.contains("`command`") && e.contains(what), "{e}");
        }
        let mut s = spec(&["sh", "{null}", "{target}", "{out}"]);
        s.timeout = Some(0.0);
        let e = ExternalMatcher::new("m", s, &[]).unwrap_err().to_string();
        assert!(e.contains("`timeout`"), "{e}");
    }
}
