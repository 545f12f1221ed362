//! Methods files (`--methods-file`): `[[method]]` tables that add variants
//! of the built-in methods and external programs, read and checked before
//! anything runs.

use crate::methods::{DIAGNOSTIC, NAMES, unknown};
use anyhow::{Context, Result, anyhow, bail};
use benchmark::external::ExternalSpec;
use benchmark::names::MethodName;
use std::path::{Path, PathBuf};

/// One `[[method]]` of a methods file.
#[derive(Debug)]
pub(crate) enum FileMethod {
    /// A built-in method with other parameters.
    Variant {
        builtin: String,
        params: toml::Table,
    },
    /// A program.
    External(ExternalSpec),
}

/// A methods file: `[[method]]` tables, each either a variant (`name`,
/// `builtin`, `params`) or an external program (`name`, `command`, `density`
/// and the optional fields of [`ExternalSpec`]).
#[derive(Debug)]
pub struct MethodsFile {
    pub(crate) path: PathBuf,
    methods: Vec<(MethodName, FileMethod)>,
}

impl MethodsFile {
    /// Read and check `path`: names unique, new and usable as file names,
    /// every field known. Parameters are checked when the methods are built.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
        Self::parse(path, &text)
    }

    pub(crate) fn parse(path: &Path, text: &str) -> Result<Self> {
        let file = path.display();
        let doc: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let line = e
                .span()
                .map(|s| 1 + text[..s.start.min(text.len())].matches('\n').count());
            anyhow!(
                "{file}:{}: {}",
                line.map_or("?".into(), |l| l.to_string()),
                e.message().trim()
            )
        })?;
        if let Some(key) = doc.keys().find(|k| *k != "method") {
            bail!("{file}: unknown key `{key}` (expected `[[method]]` tables)");
        }
        let entries = match doc.get("method") {
            None => bail!("{file}: no `[[method]]` table"),
            Some(toml::Value::Array(a)) => a.clone(),
            Some(_) => bail!("{file}: `method` must be an array of tables (`[[method]]`)"),
        };
        let mut methods: Vec<(MethodName, FileMethod)> = Vec::new();
        for (k, entry) in entries.into_iter().enumerate() {
            let toml::Value::Table(mut t) = entry else {
                bail!("{file}: method {}: not a table", k + 1);
            };
            let name = match t.remove("name") {
                Some(toml::Value::String(s)) => s,
                Some(_) => bail!("{file}: method {}: `name` must be a string", k + 1),
                None => bail!("{file}: method {}: no `name`", k + 1),
            };
            let name =
                MethodName::new(&name).map_err(|e| anyhow!("{file}: method {}: {e}", k + 1))?;
            let at = format!("{file}: method `{name}`");
            if let Some(builtin) = NAMES
                .iter()
                .chain(DIAGNOSTIC.iter())
                .find(|b| name.collides(b))
            {
                bail!("{at}: the name of a built-in method (`{builtin}`)");
            }
            if let Some((other, _)) = methods.iter().find(|(n, _)| name.collides(n)) {
                if *other == name {
                    bail!("{at}: named twice");
                }
                bail!(
                    "{at}: differs from `{other}` only in case (one folder on a case-insensitive file system)"
                );
            }
            let method = match (t.contains_key("builtin"), t.contains_key("command")) {
                (true, true) => bail!("{at}: give `builtin` or `command`, not both"),
                (false, false) => {
                    bail!("{at}: needs `builtin` (a variant) or `command` (a program)")
                }
                (true, false) => {
                    let builtin = match t.remove("builtin") {
                        Some(toml::Value::String(s)) => s,
                        _ => bail!("{at}: `builtin` must be a string"),
                    };
                    let params = match t.remove("params") {
                        None => toml::Table::new(),
                        Some(toml::Value::Table(p)) => p,
                        Some(_) => bail!("{at}: `params` must be a table"),
                    };
                    if let Some(key) = t.keys().next() {
                        bail!(
                            "{at}: unknown field `{key}` (a variant has `name`, `builtin`, `params`)"
                        );
                    }
                    if !NAMES.contains(&builtin.as_str()) && !DIAGNOSTIC.contains(&builtin.as_str())
                    {
                        bail!("{at}: {}", unknown(&builtin));
                    }
                    FileMethod::Variant { builtin, params }
                }
                (false, true) => {
                    let spec: ExternalSpec = toml::Value::Table(t)
                        .try_into()
                        .map_err(|e| anyhow!("{at}: {}", e.message().trim()))?;
                    FileMethod::External(spec)
                }
            };
            methods.push((name, method));
        }
        Ok(Self {
            path: path.to_path_buf(),
            methods,
        })
    }

    /// The names, in file order.
    pub fn names(&self) -> Vec<&str> {
        self.methods.iter().map(|(n, _)| n.as_str()).collect()
    }

    pub(crate) fn get(&self, name: &str) -> Option<&FileMethod> {
        self.methods
            .iter()
            .find(|(n, _)| n.as_str() == name)
            .map(|(_, m)| m)
    }
}
