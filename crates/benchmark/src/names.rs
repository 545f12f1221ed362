//! Names that become file names: a method's name (in records, maps, tables
//! and `sweep.json`) and a pair's stem. Every entry point (a methods file,
//! `--methods`, `runner score --name`) and every reader of a results
//! directory (`sweep.json`, records) goes through [`MethodName::new`], and
//! every path of a run's file is built by [`run_file`], which checks both
//! parts again: no name read from anywhere can make a path outside its
//! directory.

use dataset::PairKey;
use mesh_core::io::excerpt;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Why a string cannot be a method's name.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum NameProblem {
    /// The empty string.
    #[error("a name cannot be empty")]
    Empty,
    /// Longer than [`MethodName::MAX_LEN`] bytes.
    #[error("a name has at most {max} characters, this one has {len}", max = MethodName::MAX_LEN)]
    TooLong {
        /// Its length in bytes.
        len: usize,
    },
    /// A character outside `A-Z a-z 0-9 - _ .`.
    #[error(
        "a name is letters, digits, `-`, `_` and `.`, and {} (character {at}) is not",
        shown(*.character)
    )]
    Character {
        /// The first such character.
        character: char,
        /// Its position, counted from 1.
        at: usize,
    },
    /// A leading `.` (a hidden file, `.` or `..`).
    #[error("a name cannot start with `.`")]
    LeadingDot,
}

/// A character as a message shows it: quoted, control characters escaped.
fn shown(c: char) -> String {
    format!("`{}`", c.escape_debug())
}

/// A string that cannot be a method's name, and why.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("method name `{}`: {problem}", excerpt(name))]
pub struct NameError {
    /// The string given.
    pub name: String,
    /// What is wrong with it.
    pub problem: NameProblem,
}

/// A method's name: 1 to 64 ASCII letters, digits, `-`, `_` and `.`, not
/// starting with `.`, so it is one plain component of a path on every file
/// system. Two names that differ only in case are the same method for
/// [`MethodName::collides`] (their folders would be one on a
/// case-insensitive file system).
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct MethodName(String);

impl MethodName {
    /// The longest name, in bytes.
    pub const MAX_LEN: usize = 64;

    /// `name`, checked.
    pub fn new(name: &str) -> Result<Self, NameError> {
        let problem = if name.is_empty() {
            Some(NameProblem::Empty)
        } else if let Some((at, character)) = name
            .chars()
            .enumerate()
            .find(|(_, c)| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')))
        {
            Some(NameProblem::Character {
                character,
                at: at + 1,
            })
        } else if name.len() > Self::MAX_LEN {
            Some(NameProblem::TooLong { len: name.len() })
        } else if name.starts_with('.') {
            Some(NameProblem::LeadingDot)
        } else {
            None
        };
        match problem {
            Some(problem) => Err(NameError {
                name: name.to_string(),
                problem,
            }),
            None => Ok(Self(name.to_string())),
        }
    }

    /// The name.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// Whether `other` names the same folder on a case-insensitive file
    /// system (`SM1` and `sm1`).
    pub fn collides(&self, other: &str) -> bool {
        self.0.eq_ignore_ascii_case(other)
    }
}

impl TryFrom<String> for MethodName {
    type Error = NameError;

    fn try_from(s: String) -> Result<Self, Self::Error> {
        Self::new(&s)
    }
}

impl From<MethodName> for String {
    fn from(n: MethodName) -> Self {
        n.0
    }
}

impl std::fmt::Display for MethodName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::ops::Deref for MethodName {
    type Target = str;

    fn deref(&self) -> &str {
        &self.0
    }
}

impl AsRef<str> for MethodName {
    fn as_ref(&self) -> &str {
        &self.0
    }
}

impl std::str::FromStr for MethodName {
    type Err = NameError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::new(s)
    }
}

/// Why a string is not a pair's stem.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("pair `{}`: {reason}", excerpt(given))]
pub struct PairNameError {
    /// The string given.
    pub given: String,
    /// Why it is not `NNNN.class.k`, or that it is not written as one.
    pub reason: String,
}

/// `pair` as a pair's stem: a [`PairKey`] written as [`PairKey::stem`]
/// writes it (`0002.holes.3`, not `2.holes.3`).
pub fn pair_key(pair: &str) -> Result<PairKey, PairNameError> {
    let key: PairKey = pair.parse().map_err(|reason| PairNameError {
        given: pair.to_string(),
        reason,
    })?;
    if key.stem() != pair {
        return Err(PairNameError {
            given: pair.to_string(),
            reason: format!("written `{}` in a results directory", key.stem()),
        });
    }
    Ok(key)
}

/// Why a run's file cannot be named.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RunFileError {
    /// The method's name.
    #[error(transparent)]
    Method(#[from] NameError),
    /// The pair's stem.
    #[error(transparent)]
    Pair(#[from] PairNameError),
}

/// `dir/METHOD/PAIR.ext`, with both names checked: the one way a run's
/// record, map, errors or picture is given a path, so that nothing read
/// from a results directory can name a file outside `dir`.
pub fn run_file(dir: &Path, method: &str, pair: &str, ext: &str) -> Result<PathBuf, RunFileError> {
    let method = MethodName::new(method)?;
    pair_key(pair)?;
    Ok(dir.join(method.as_str()).join(format!("{pair}.{ext}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_one_plain_path_component() {
        for good in ["sm1", "fm-k80", "my_method.v2", "A", &"x".repeat(64)] {
            assert!(MethodName::new(good).is_ok(), "{good}");
        }
        let problem = |s: &str| MethodName::new(s).map(|_| ()).map_err(|e| e.problem);
        assert_eq!(problem(""), Err(NameProblem::Empty));
        assert_eq!(
            problem(&"x".repeat(65)),
            Err(NameProblem::TooLong { len: 65 })
        );
        assert_eq!(problem(".hidden"), Err(NameProblem::LeadingDot));
        assert_eq!(problem(".."), Err(NameProblem::LeadingDot));
        assert_eq!(
            problem("../../escape"),
            Err(NameProblem::Character {
                character: '/',
                at: 3
            })
        );
        assert_eq!(
            problem("a b"),
            Err(NameProblem::Character {
                character: ' ',
                at: 2
            })
        );
        assert!(matches!(
            problem("/abs/path"),
            Err(NameProblem::Character { character: '/', .. })
        ));
        assert!(matches!(
            problem("tab\\input{x}"),
            Err(NameProblem::Character {
                character: '\\',
                ..
            })
        ));
    }

    #[test]
    fn a_long_name_is_said_to_be_long_and_a_bad_one_is_cut_in_the_message() {
        let long = MethodName::new(&"a".repeat(70)).unwrap_err().to_string();
        assert!(
            long.contains("at most 64 characters, this one has 70"),
            "{long}"
        );
        let huge = MethodName::new(&format!("{}/", "a".repeat(100_000)))
            .unwrap_err()
            .to_string();
        assert!(huge.len() < 500, "{} bytes", huge.len());
        let escape = MethodName::new("a\u{1b}[31m").unwrap_err().to_string();
        assert!(!escape.contains('\u{1b}'), "{escape:?}");
    }

    #[test]
    fn names_differing_in_case_collide() {
        let sm1 = MethodName::new("sm1").unwrap();
        assert!(sm1.collides("SM1"));
        assert!(!sm1.collides("sm2"));
    }

    #[test]
    fn names_are_checked_when_read_as_json() {
        let ok: MethodName = serde_json::from_str("\"fm\"").unwrap();
        assert_eq!(ok.as_str(), "fm");
        assert!(serde_json::from_str::<MethodName>("\"../evil\"").is_err());
    }

    #[test]
    fn run_files_stay_in_their_directory() {
        let dir = Path::new("/out/records");
        assert_eq!(
            run_file(dir, "fm", "0001.holes.3", "json").unwrap(),
            Path::new("/out/records/fm/0001.holes.3.json")
        );
        assert!(run_file(dir, "../x", "0001.holes.3", "json").is_err());
        assert!(run_file(dir, "fm", "../../0001.holes.3", "json").is_err());
        assert!(run_file(dir, "fm", "1.holes.3", "json").is_err());
        assert!(run_file(dir, "fm", "", "json").is_err());
    }

    mod properties {
        use super::*;
        use proptest::prelude::*;
        use std::path::Component;

        /// Strings made of what paths are made of (separators, dots, drive
        /// letters, NUL, control and non-ASCII characters) and plain names.
        fn pathish() -> impl Strategy<Value = String> {
            prop_oneof![
                "[a-zA-Z0-9_.-]{0,70}",
                "[./\\\\:~a-z0-9 \\x00-\\x1f]{0,12}",
                "(\\.\\./|/|\\\\|C:|~|[a-z0-9]{1,4}|\\.|\\.\\.){1,6}",
                any::<String>(),
            ]
        }

        /// Pair stems, well formed or near it.
        fn pair() -> impl Strategy<Value = String> {
            prop_oneof![
                "[0-9]{4}\\.(holes|isometry|null)\\.[0-5]",
                "[./0-9a-z]{0,12}\\.(holes|isometry)\\.[0-9/.]{1,3}",
                pathish(),
            ]
        }

        proptest! {
            #![proptest_config(ProptestConfig { cases: 5000, ..ProptestConfig::default() })]

            #[test]
            fn no_name_makes_a_path_outside_its_directory(method in pathish(), pair in pair()) {
                let dir = Path::new("/results/records");
                if let Ok(path) = run_file(dir, &method, &pair, "json") {
                    let rest = path.strip_prefix(dir).map_err(|_| {
                        TestCaseError::fail(format!("{path:?} is outside {dir:?}"))
                    })?;
                    let parts: Vec<Component> = rest.components().collect();
                    prop_assert_eq!(parts.len(), 2, "{:?}", path);
                    prop_assert!(
                        parts.iter().all(|c| matches!(c, Component::Normal(_))),
                        "{:?}", path
                    );
                    let expected = format!("{method}/{pair}.json");
                    prop_assert_eq!(rest.to_str(), Some(expected.as_str()));
                }
                // A name is accepted alike by every reader of it.
                let checked = MethodName::new(&method).is_ok();
                prop_assert_eq!(method.parse::<MethodName>().is_ok(), checked);
                let json = serde_json::to_string(&method).unwrap_or_default();
                prop_assert_eq!(serde_json::from_str::<MethodName>(&json).is_ok(), checked);
            }
        }
    }
}
