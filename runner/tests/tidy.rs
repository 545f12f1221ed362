//! The house rules, checked on the source tree (as rust-analyzer's tidy
//! test does): no method crate depends on another and the shared crates on
//! none, mesh-core's modules import each other without a circle, library
//! code does not print, every crate takes the workspace's lints, no source
//! file passes 600 lines.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

/// The crates that implement a method: each depends on mesh-core and
/// geodesics at most, never on another method.
const METHOD_CRATES: [&str; 4] = ["spectral-matching", "lb-matching", "gmds", "fmap-matching"];

/// The crates every method may build on: they depend on no method.
const SHARED_CRATES: [&str; 3] = ["mesh-core", "geodesics", "match-kit"];

/// The longest a source file may be.
const MAX_LINES: usize = 600;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.filter_map(|e| e.ok()) {
        let p = e.path();
        if p.is_dir() {
            out.extend(rust_files(&p));
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// The workspace's member directories: `crates/*` and `runner`.
fn members() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    dirs.push(root().join("runner"));
    dirs.sort();
    dirs
}

/// The names in a manifest's `[dependencies]` table.
fn dependencies(manifest: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut inside = false;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            inside = line == "[dependencies]";
            continue;
        }
        if inside && let Some((name, _)) = line.split_once(['=', '.']) {
            let name = name.trim();
            if !name.is_empty() && !name.starts_with('#') {
                names.push(name.to_string());
            }
        }
    }
    names
}

#[test]
fn no_method_crate_depends_on_another() {
    for method in METHOD_CRATES {
        let manifest =
            std::fs::read_to_string(root().join("crates").join(method).join("Cargo.toml")).unwrap();
        let deps = dependencies(&manifest);
        assert!(
            deps.contains(&"mesh-core".to_string()),
            "{method}: {deps:?}"
        );
        for other in METHOD_CRATES.iter().filter(|o| **o != method) {
            assert!(
                !deps.iter().any(|d| d == other),
                "{method} depends on {other}"
            );
        }
    }
}

#[test]
fn shared_crates_depend_on_no_method() {
    for shared in SHARED_CRATES {
        let manifest =
            std::fs::read_to_string(root().join("crates").join(shared).join("Cargo.toml")).unwrap();
        let deps = dependencies(&manifest);
        for method in METHOD_CRATES {
            assert!(
                !deps.iter().any(|d| d == method),
                "{shared} depends on {method}"
            );
        }
    }
}

/// The code of a file before its unit tests (which may import anything).
fn code_of(file: &Path) -> String {
    let text = std::fs::read_to_string(file).unwrap();
    text.split("#[cfg(test)]").next().unwrap_or("").to_string()
}

/// The first path segments named after `crate::` in `code`: `crate::a::b`
/// gives `a`, `crate::{a, b::c}` gives `a` and `b`.
fn crate_paths(code: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let group = &group[..group.find('}').unwrap_or(group.len())];
            out.extend(group.split(',').map(ident).filter(|s| !s.is_empty()));
        } else {
            out.push(ident(rest));
        }
    }
    out
}

#[test]
fn mesh_core_modules_import_each_other_without_a_circle() {
    let src = root().join("crates/mesh-core/src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let modules: Vec<String> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod "))
        .map(|m| m.trim_end_matches(';').to_string())
        .collect();
    // A name re-exported at the root belongs to the module it comes from.
    let mut owner = std::collections::HashMap::new();
    for line in lib.lines().filter_map(|l| l.strip_prefix("pub use ")) {
        let Some((module, names)) = line.split_once("::") else {
            continue;
        };
        for name in names.trim_end_matches(';').split([',', '{', '}', ' ']) {
            if !name.is_empty() {
                owner.insert(name.to_string(), module.to_string());
            }
        }
    }
    let mut imports: std::collections::BTreeMap<&str, std::collections::BTreeSet<String>> =
        Default::default();
    for module in &modules {
        let dir = src.join(module);
        let files = if dir.is_dir() {
            rust_files(&dir)
        } else {
            vec![src.join(format!("{module}.rs"))]
        };
        let entry = imports.entry(module).or_default();
        for file in files {
            for name in crate_paths(&code_of(&file)) {
                let target = owner.get(&name).cloned().unwrap_or(name);
                if modules.contains(&target) && &target != module {
                    entry.insert(target);
                }
            }
        }
    }
    // Depth-first search for a back edge; the path to it is the circle.
    fn visit<'a>(
        m: &'a str,
        imports: &'a std::collections::BTreeMap<&str, std::collections::BTreeSet<String>>,
        path: &mut Vec<&'a str>,
        done: &mut std::collections::BTreeSet<&'a str>,
    ) -> Option<String> {
        if let Some(at) = path.iter().position(|p| *p == m) {
            return Some(format!("{} -> {m}", path[at..].join(" -> ")));
        }
        if !done.insert(m) {
            return None;
        }
        path.push(m);
        for next in imports.get(m).into_iter().flatten() {
            if let Some(circle) = visit(next, imports, path, done) {
                return Some(circle);
            }
        }
        path.pop();
        None
    }
    assert!(imports.len() > 10, "modules found: {:?}", imports.keys());
    let mut done = Default::default();
    for m in imports.keys() {
        if let Some(circle) = visit(m, &imports, &mut Vec::new(), &mut done) {
            panic!("mesh-core modules import each other: {circle}\n{imports:#?}");
        }
    }
}

#[test]
fn every_crate_takes_the_workspace_lints() {
    for dir in members() {
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        let lints = manifest
            .split("[lints]")
            .nth(1)
            .is_some_and(|rest| rest.trim_start().starts_with("workspace = true"));
        assert!(lints, "{}: no `[lints] workspace = true`", dir.display());
    }
}

#[test]
fn library_code_does_not_print() {
    let printing = ["println!", "print!(", "eprintln!", "eprint!(", "dbg!("];
    let mut found = Vec::new();
    // The runner prints by design; the test kit is dev-only, for tests.
    let printing_allowed = |d: &PathBuf| d.ends_with("runner") || d.ends_with("test-kit");
    for dir in members().into_iter().filter(|d| !printing_allowed(d)) {
        for file in rust_files(&dir.join("src")) {
            if file.components().any(|c| c.as_os_str() == "bin") {
                continue;
            }
            let text = std::fs::read_to_string(&file).unwrap();
            // Unit tests at the end of a file may print.
            let code = text.split("#[cfg(test)]").next().unwrap_or("");
            for (i, line) in code.lines().enumerate() {
                let line = line.trim_start();
                if line.starts_with("//") {
                    continue;
                }
                if printing.iter().any(|p| line.contains(p)) {
                    found.push(format!("{}:{}: {line}", file.display(), i + 1));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "library code prints:\n{}",
        found.join("\n")
    );
}

#[test]
fn no_source_file_passes_600_lines() {
    let mut long = Vec::new();
    for dir in members() {
        for file in rust_files(&dir) {
            let lines = std::fs::read_to_string(&file).unwrap().lines().count();
            if lines > MAX_LINES {
                long.push(format!("{}: {lines} lines", file.display()));
            }
        }
    }
    assert!(
        long.is_empty(),
        "files over {MAX_LINES} lines:\n{}",
        long.join("\n")
    );
}
