//! The methods the runner knows: the one place a new matcher crate registers,
//! and the methods files (`--methods-file`) that add variants of them and
//! external programs.

use crate::console::note;
use crate::methods_file::{FileMethod, MethodsFile};
use anyhow::{Result, anyhow, bail};
use benchmark::external::ExternalMatcher;
use benchmark::sweep::Method;
use mesh_core::Matcher;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// Names of every registered method, in table order.
pub const NAMES: [&str; 6] = ["sm1", "sm2", "lb1", "lb2", "gmds", "fm"];

/// Diagnostic methods that fail on purpose (an error, a panic) or spin on
/// both cores until their run is stopped, to check that a sweep records a
/// failure and goes on and that a stopped run frees its cores; never part
/// of `--all-methods`.
pub const DIAGNOSTIC: [&str; 3] = ["x-fail", "x-panic", "x-spin"];

/// Extra time an external method's thread is given beyond its own time-out,
/// for writing its meshes and reading its map: the program is killed at its
/// time-out, so the record says so rather than the sweep giving up on it.
const EXTERNAL_GRACE: Duration = Duration::from_secs(30);

/// What a diagnostic method does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Diagnostic {
    Fail,
    Panic,
    Spin,
}

/// A diagnostic method ([`DIAGNOSTIC`]).
struct Failing {
    does: Diagnostic,
}

impl Matcher for Failing {
    fn name(&self) -> &str {
        match self.does {
            Diagnostic::Fail => "x-fail",
            Diagnostic::Panic => "x-panic",
            Diagnostic::Spin => "x-spin",
        }
    }

    fn density(&self) -> mesh_core::Density {
        mesh_core::Density::Dense
    }

    fn correspond(
        &self,
        _null: &mesh_core::Shape,
        _target: &mesh_core::Shape,
        cancel: &mesh_core::Cancel,
    ) -> std::result::Result<mesh_core::Correspondence, mesh_core::MatchError> {
        match self.does {
            Diagnostic::Panic => panic!("x-panic panics on purpose"),
            Diagnostic::Fail => Err(mesh_core::MatchError::InvalidOutput {
                defect: mesh_core::OutputDefect::NoPairs,
            }),
            Diagnostic::Spin => loop {
                // Every core busy, each checking the run's stop condition
                // as a method's inner loop does.
                rayon::broadcast(|_| {
                    let mut x = 1u64;
                    for _ in 0..1_000_000 {
                        x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                    }
                    std::hint::black_box(x);
                });
                cancel.check()?;
            },
        }
    }
}

pub(crate) fn unknown(name: &str) -> anyhow::Error {
    anyhow!(
        "unknown method `{name}` (expected one of {}; diagnostic: {})",
        NAMES.join(", "),
        DIAGNOSTIC.join(", ")
    )
}

/// `params` as the parameter struct `P` (defaults for what it leaves out).
/// Each key is tried alone first, so that an unknown or ill-typed field is
/// named in the error.
fn parse_params<P: DeserializeOwned>(params: &toml::Table) -> Result<P> {
    for (key, value) in params {
        let mut one = toml::Table::new();
        one.insert(key.clone(), value.clone());
        toml::Value::Table(one)
            .try_into::<P>()
            .map_err(|e| anyhow!("params.{key}: {}", e.message().trim()))?;
    }
    toml::Value::Table(params.clone())
        .try_into::<P>()
        .map_err(|e| anyhow!("params: {}", e.message().trim()))
}

/// A built-in matcher and every parameter it runs with, defaults included,
/// as its records' provenance names them: a resumed sweep whose build
/// changed a default runs the method again instead of keeping records made
/// under the old one.
struct Built {
    matcher: Box<dyn Matcher>,
    params: String,
}

impl Built {
    /// `params` read as `P` over its defaults, then `make` (which
    /// validates them).
    fn from<P, M>(
        name: &str,
        params: &toml::Table,
        make: impl FnOnce(P) -> std::result::Result<M, mesh_core::MatchError>,
    ) -> Result<Self>
    where
        P: DeserializeOwned + std::fmt::Debug + Copy,
        M: Matcher + 'static,
    {
        let p: P = parse_params(params)?;
        Ok(Self {
            matcher: Box::new(make(p)?),
            params: format!("{name} {p:?}"),
        })
    }
}

/// The built-in matcher `name` with `params` over its defaults, validated.
fn with_params(name: &str, params: &toml::Table) -> Result<Built> {
    use lb_matching::LbMatcher;
    use spectral_matching::SpectralMatcher;
    let no_params = || -> Result<()> {
        if let Some(key) = params.keys().next() {
            bail!("params.{key}: `{name}` takes no parameters");
        }
        Ok(())
    };
    Ok(match name {
        "sm1" => Built::from(name, params, SpectralMatcher::sm1)?,
        "sm2" => Built::from(name, params, SpectralMatcher::sm2)?,
        "lb1" => Built::from(name, params, LbMatcher::lb1)?,
        "lb2" => Built::from(name, params, LbMatcher::lb2)?,
        "gmds" => Built::from(name, params, gmds::GmdsMatcher::new)?,
        "fm" => Built::from(name, params, fmap_matching::FmMatcher::new)?,
        "x-fail" | "x-panic" | "x-spin" => {
            no_params()?;
            let does = match name {
                "x-fail" => Diagnostic::Fail,
                "x-panic" => Diagnostic::Panic,
                _ => Diagnostic::Spin,
            };
            Built {
                matcher: Box::new(Failing { does }),
                params: name.to_string(),
            }
        }
        _ => return Err(unknown(name)),
    })
}

/// Where methods are looked up, and how long each may take on a pair.
pub struct Catalog {
    file: Option<MethodsFile>,
    pair_timeout: Option<f64>,
    cache: PathBuf,
}

impl Catalog {
    /// The built-in methods, and those of `methods_file` if given.
    pub fn new(
        methods_file: Option<&Path>,
        pair_timeout: Option<f64>,
        cache: PathBuf,
    ) -> Result<Self> {
        let file = methods_file.map(MethodsFile::read).transpose()?;
        Ok(Self {
            file,
            pair_timeout,
            cache,
        })
    }

    /// The methods a sweep runs: the built-in ones (`--all-methods`) or those
    /// named (`--methods`, built-in or from the file), then every method of
    /// the file unless `--methods` names some of them (then only those).
    pub fn select(&self, all: bool, named: &[String]) -> Result<Vec<String>> {
        let mut names: Vec<String> = if all {
            NAMES.iter().map(|s| s.to_string()).collect()
        } else {
            named.to_vec()
        };
        if let Some(file) = &self.file {
            let picks_from_file = named.iter().any(|n| file.get(n).is_some());
            if !picks_from_file {
                names.extend(file.names().into_iter().map(String::from));
            }
        }
        let mut seen = std::collections::HashSet::new();
        names.retain(|n| seen.insert(n.clone()));
        if names.is_empty() {
            bail!(
                "no method to run: give --all-methods, --methods (one of {}) or --methods-file",
                NAMES.join(", ")
            );
        }
        Ok(names)
    }

    /// The method `name`, built (and so validated) now.
    pub fn method(&self, name: &str) -> Result<Method> {
        // Time-outs are checked where they are read (`--pair-timeout`, the
        // methods file); one that is not a time here is no time-out.
        let secs = |t: Option<f64>| t.and_then(|t| benchmark::sweep::pair_seconds(t).ok());
        let from_file = self.file.as_ref().and_then(|f| f.get(name).map(|m| (f, m)));
        let Some((file, m)) = from_file else {
            let built = with_params(name, &toml::Table::new())?;
            return Ok(Method {
                name: name.to_string(),
                matcher: Arc::from(built.matcher),
                timeout: secs(self.pair_timeout),
                params: built.params,
            });
        };
        let at = || format!("{}: method `{name}`", file.path.display());
        Ok(match m {
            FileMethod::Variant { builtin, params } => {
                let built = with_params(builtin, params).map_err(|e| anyhow!("{}: {e:#}", at()))?;
                Method {
                    name: name.to_string(),
                    matcher: Arc::from(built.matcher),
                    timeout: secs(self.pair_timeout),
                    params: built.params,
                }
            }
            FileMethod::External(spec) => {
                let mut spec = spec.clone();
                spec.timeout = spec.timeout.or(self.pair_timeout);
                let timeout = secs(spec.timeout).map(|t| t + EXTERNAL_GRACE);
                let params = format!("external {spec:?}");
                let ext = ExternalMatcher::new(name, spec, &[("cache", self.cache.as_path())])
                    .map_err(|e| anyhow!("{}: {e}", at()))?;
                Method {
                    name: name.to_string(),
                    matcher: Arc::new(ext),
                    timeout,
                    params,
                }
            }
        })
    }
}

/// `--pair-timeout`: a positive number of seconds, at most
/// [`benchmark::sweep::MAX_PAIR_SECONDS`].
pub fn parse_pair_timeout(text: &str) -> std::result::Result<f64, String> {
    let seconds: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    benchmark::sweep::pair_seconds(seconds)?;
    Ok(seconds)
}

/// Arguments of `runner match`.
#[derive(clap::Args)]
pub struct MatchArgs {
    /// The null shape X.
    null: PathBuf,
    /// The transformed shape Y.
    target: PathBuf,
    /// The method: built in, or from `--methods-file`.
    #[arg(long)]
    method: String,
    /// A methods file (variants and external programs).
    #[arg(long)]
    methods_file: Option<PathBuf>,
    /// Write the correspondence here (dense: the labels format, one 1-based
    /// vertex of X per vertex of Y; sparse: lines `y x`); default: standard
    /// output.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: &MatchArgs) -> Result<Option<serde_json::Value>> {
    let catalog = Catalog::new(
        a.methods_file.as_deref(),
        None,
        crate::generate::cache_root(None),
    )?;
    let method = catalog.method(&a.method)?;
    let out = mesh_core::io::Output::resolve(a.out.as_deref().unwrap_or(Path::new("-")))?;
    let m = method.matcher;
    let x = mesh_core::io::read_mesh(&a.null)?;
    let y = mesh_core::io::read_mesh(&a.target)?;
    let sx = mesh_core::Shape::new(a.null.display().to_string(), x)
        .with_origin(format!("X = {}", a.null.display()));
    let sy = mesh_core::Shape::new(a.target.display().to_string(), y)
        .with_origin(format!("Y = {}", a.target.display()));
    let start = std::time::Instant::now();
    m.prepare(&sx)?;
    let prepared = start.elapsed().as_secs_f64();
    let c = m.correspond(&sx, &sy, &mesh_core::Cancel::never())?;
    let total = start.elapsed().as_secs_f64();
    benchmark::mapfile::save_correspondence(&c, out.given.as_path())?;
    if out.kind == mesh_core::io::OutputKind::Stdout {
        // The map went to standard output; the timing goes to standard error.
        note!(
            "{}: {:.2} s ({:.2} s preparing the null)",
            method.name,
            total,
            prepared
        );
        return Ok(None);
    }
    Ok(Some(serde_json::json!({
        "method": method.name,
        "null": a.null.display().to_string(),
        "target": a.target.display().to_string(),
        "out": a.out.as_ref().map(|p| p.display().to_string()),
        "pairs": c.pairs.len(),
        "seconds": total,
        "prepare_seconds": prepared,
        "diagnostics": c.diagnostics,
    })))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<MethodsFile> {
        MethodsFile::parse(Path::new("m.toml"), text)
    }

    fn build(text: &str, name: &str) -> Result<Method> {
        let catalog = Catalog {
            file: Some(parse(text)?),
            pair_timeout: Some(7.0),
            cache: PathBuf::from("/cache"),
        };
        catalog.method(name)
    }

    #[test]
    fn every_method_of_the_example_file_builds() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../methods/examples.toml");
        let catalog = Catalog::new(Some(&path), None, PathBuf::from("/cache")).unwrap();
        let names = catalog.select(false, &[]).unwrap();
        for name in ["pyfm", "fm-k80", "sm1-handles", "sm2-handles"] {
            assert!(names.iter().any(|n| n == name), "{name} missing: {names:?}");
        }
        // The variants in full; an external program is made by its setup
        // script, which a test does not run.
        let file = catalog.file.as_ref().unwrap();
        for name in &names {
            if let Some(FileMethod::External(_)) = file.get(name) {
                continue;
            }
            let m = catalog
                .method(name)
                .unwrap_or_else(|e| panic!("{name}: {e:#}"));
            assert_eq!(&m.name, name);
        }
    }

    #[test]
    fn variants_take_validated_parameters() {
        let text = "[[method]]\nname = \"fm-k80\"\nbuiltin = \"fm\"\nparams = { k_max = 80 }\n";
        let m = build(text, "fm-k80").unwrap();
        assert_eq!(m.name, "fm-k80");
        assert_eq!(m.timeout, Some(Duration::from_secs(7)));
        for (params, what) in [
            ("{ k_maxx = 80 }", "params.k_maxx: unknown field `k_maxx`"),
            ("{ k_max = \"many\" }", "params.k_max: invalid type"),
            ("{ k_max = 0 }", "k_max"),
        ] {
            let text = format!("[[method]]\nname = \"v\"\nbuiltin = \"fm\"\nparams = {params}\n");
            let e = format!("{:#}", build(&text, "v").err().unwrap());
            assert!(
                e.starts_with("m.toml: method `v`: ") && e.contains(what),
                "{e}"
            );
        }
        let e = format!(
            "{:#}",
            build(
                "[[method]]\nname = \"s\"\nbuiltin = \"sm1\"\nparams = { distance = \"miles\" }\n",
                "s"
            )
            .err()
            .unwrap()
        );
        assert!(
            e.contains("params.distance: unknown variant `miles`"),
            "{e}"
        );
    }

    #[test]
    fn external_methods_are_checked_before_any_run() {
        let text = "[[method]]\nname = \"ext\"\ncommand = [\"sh\", \"{null}\", \"{target}\", \"{out}\"]\ndensity = \"dense\"\ntimeout = 3\n";
        let m = build(text, "ext").unwrap();
        assert_eq!(m.timeout, Some(Duration::from_secs(3) + EXTERNAL_GRACE));
        for (text, what) in [
            (
                "[[method]]\nname = \"e\"\ncommand = [\"sh\", \"{null}\", \"{target}\", \"{out}\"]\ndensity = \"dense\"\nformt = \"off\"\n",
                "unknown field `formt`",
            ),
            (
                "[[method]]\nname = \"e\"\ncommand = [\"sh\", \"{null}\", \"{target}\", \"{out}\"]\ndensity = \"thick\"\n",
                "unknown variant `thick`",
            ),
            (
                "[[method]]\nname = \"e\"\ncommand = [\"sh\", \"{null}\", \"{target}\", \"{out}\"]\n",
                "missing field `density`",
            ),
            (
                "[[method]]\nname = \"e\"\ncommand = [\"p\"]\ndensity = \"dense\"\n",
                "does not name `{null}`",
            ),
        ] {
            let e = format!("{:#}", build(text, "e").err().unwrap());
            assert!(
                e.starts_with("m.toml: method `e`: ") && e.contains(what),
                "{e}"
            );
        }
    }

    #[test]
    fn malformed_files_are_refused_with_the_place() {
        for (text, what) in [
            ("[[method]]\nname = \"fm\"\nbuiltin = \"fm\"\n", "built-in"),
            (
                "[[method]]\nname = \"a\"\nbuiltin = \"fm\"\n[[method]]\nname = \"a\"\nbuiltin = \"sm1\"\n",
                "named twice",
            ),
            (
                "[[method]]\nname = \"a b\"\nbuiltin = \"fm\"\n",
                "a name is",
            ),
            ("[[method]]\nname = \"a\"\n", "needs `builtin`"),
            (
                "[[method]]\nname = \"a\"\nbuiltin = \"zz\"\n",
                "unknown method `zz`",
            ),
            (
                "[[method]]\nname = \"a\"\nbuiltin = \"fm\"\nextra = 1\n",
                "unknown field `extra`",
            ),
            ("[methods]\n", "unknown key `methods`"),
            ("[[method]]\nname = \"a\n", "m.toml:2:"),
        ] {
            let e = parse(text)
                .err()
                .map(|e| format!("{e:#}"))
                .unwrap_or_default();
            assert!(e.starts_with("m.toml") && e.contains(what), "{text:?}: {e}");
        }
    }

    #[test]
    fn the_file_joins_the_named_methods_unless_it_is_picked_from() {
        let text = "[[method]]\nname = \"a\"\nbuiltin = \"fm\"\n[[method]]\nname = \"b\"\nbuiltin = \"sm1\"\n";
        let catalog = Catalog {
            file: Some(parse(text).unwrap()),
            pair_timeout: None,
            cache: PathBuf::from("/cache"),
        };
        let s = |all, named: &[&str]| {
            let named: Vec<String> = named.iter().map(|s| s.to_string()).collect();
            catalog.select(all, &named).unwrap()
        };
        assert_eq!(s(false, &["fm"]), ["fm", "a", "b"]);
        assert_eq!(s(false, &["b"]), ["b"]);
        assert_eq!(s(false, &[]), ["a", "b"]);
        assert_eq!(s(true, &[]).len(), NAMES.len() + 2);
    }

    /// Methods files of arbitrary fields and values: each is read and its
    /// methods built, or refused with one line naming the file; never a
    /// panic (a time-out of `nan` or `1e30` once would have been).
    mod fuzzed {
        use super::*;
        use proptest::prelude::*;

        fn value() -> impl Strategy<Value = String> {
            prop_oneof![
                Just("\"fm\"".to_string()),
                Just("\"sm1\"".to_string()),
                Just("[\"sh\", \"-c\", \"true\"]".to_string()),
                Just("\"dense\"".to_string()),
                Just("nan".to_string()),
                Just("inf".to_string()),
                Just("-1".to_string()),
                Just("1e30".to_string()),
                Just("0".to_string()),
                Just("{ k = 0 }".to_string()),
                Just("{ k = -3, unknown = 1 }".to_string()),
                Just("{ zoomout_steps = 1e9 }".to_string()),
                "[a-z\"\\[\\]{}=., 0-9]{0,12}",
            ]
        }

        fn field() -> impl Strategy<Value = &'static str> {
            proptest::sample::select(vec![
                "name",
                "builtin",
                "params",
                "command",
                "density",
                "timeout",
                "map_format",
                "mesh_format",
                "bogus",
            ])
        }

        proptest! {
            #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

            #[test]
            fn methods_files_are_built_or_refused_in_one_line(
                entries in proptest::collection::vec(
                    proptest::collection::vec((field(), value()), 0..6),
                    0..3,
                ),
            ) {
                let mut text = String::new();
                for (k, fields) in entries.iter().enumerate() {
                    text.push_str("[[method]]\n");
                    text.push_str(&format!("name = \"m{k}\"\n"));
                    for (f, v) in fields {
                        text.push_str(&format!("{f} = {v}\n"));
                    }
                }
                let built = parse(&text).and_then(|file| {
                    let names: Vec<String> = file.names().into_iter().map(String::from).collect();
                    let catalog = Catalog {
                        file: Some(file),
                        pair_timeout: None,
                        cache: PathBuf::from("/cache"),
                    };
                    names.iter().try_for_each(|n| catalog.method(n).map(|_| ()))
                });
                if let Err(e) = built {
                    let line = format!("{e:#}");
                    prop_assert!(line.starts_with("m.toml"), "{}", line);
                    prop_assert!(!line.contains('\n'), "{}", line);
                }
            }
        }
    }
}
