//! The layering runs one way: no crate depends on a crate above it, and inside `systems` no
//! module names a module above it —
//!
//! ```text
//! {models, imported} ← design_file ← {controllers, certificate} ← {cases, network_design} ← analysis
//! ```
//!
//! above the crates `grid` (network formats, power flow) and `plant` (the power-system plant),
//! which know nothing of them and nothing of each other.
//!
//! — nor, inside `systems::cases`, do the plain types (`case`, `settings`, `error`) name the
//! schema (`file`) or the loading (`load`). Read from the sources as text: a `crate::x` or
//! `super::x` path outside comments is a use of `x`.

use std::path::{Path, PathBuf};

/// The layers of `systems`, lowest first; a module may use its own layer's modules only if
/// they are itself.
const SYSTEMS_LAYERS: [&[&str]; 5] = [
    &["models", "imported"],
    &["design_file"],
    &["controllers", "certificate"],
    &["cases", "network_design"],
    &["analysis"],
];

/// The workspace crates, lowest first, with the workspace crates each may depend on.
const CRATES: [(&str, &[&str]); 7] = [
    ("pgdsl-macros", &[]),
    ("grid", &[]),
    ("plant", &["grid"]),
    ("pgdsl", &["pgdsl-macros"]),
    ("systems", &["pgdsl", "pgdsl-macros", "grid", "plant"]),
    (
        "pgdsl-suite",
        &["pgdsl", "pgdsl-macros", "systems", "grid", "plant"],
    ),
    // The Python bindings wrap the suite's layers; nothing depends on them.
    (
        "pgdsl-python",
        &["pgdsl-suite", "pgdsl", "pgdsl-macros", "systems", "grid", "plant"],
    ),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a line: nothing after `//` (comments and doc comments name modules freely).
fn code(line: &str) -> &str {
    line.split("//").next().unwrap_or("")
}

/// The module names that follow `prefix` (`crate::`, `super::`) on the code lines of `text`,
/// with their line numbers.
fn paths_after<'a>(text: &'a str, prefix: &str) -> Vec<(usize, &'a str)> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = code(line);
        for (at, _) in line.match_indices(prefix) {
            let rest = &line[at + prefix.len()..];
            let name: &str = rest
                .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                .next()
                .unwrap_or("");
            if !name.is_empty() {
                found.push((n + 1, name));
            }
        }
    }
    found
}

fn layer_of(module: &str) -> Option<usize> {
    SYSTEMS_LAYERS.iter().position(|l| l.contains(&module))
}

/// Every upward `crate::` use between the layers of `systems`.
fn upward_uses(src: &Path) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut problems = Vec::new();
    for file in files {
        let rel = file.strip_prefix(src).unwrap();
        let own = rel.components().next().unwrap().as_os_str().to_string_lossy();
        let own = own.trim_end_matches(".rs");
        let Some(own_layer) = layer_of(own) else {
            continue;
        };
        let text = std::fs::read_to_string(&file).unwrap();
        for (line, used) in paths_after(&text, "crate::") {
            let Some(layer) = layer_of(used) else { continue };
            if used != own && layer >= own_layer {
                problems.push(format!("{}:{line}: `{own}` uses `{used}`", rel.display()));
            }
        }
    }
    problems
}

#[test]
fn systems_modules_use_only_lower_layers() {
    let problems = upward_uses(&root().join("systems/src"));
    assert!(problems.is_empty(), "upward uses:\n{}", problems.join("\n"));
}

#[test]
fn the_case_types_know_neither_the_schema_nor_the_loader() {
    let dir = root().join("systems/src/cases");
    let mut problems = Vec::new();
    for plain in ["case.rs", "settings.rs", "error.rs"] {
        let text = std::fs::read_to_string(dir.join(plain)).unwrap();
        for prefix in ["super::", "crate::cases::"] {
            for (line, used) in paths_after(&text, prefix) {
                if used == "file" || used == "load" {
                    problems.push(format!("cases/{plain}:{line}: uses `{used}`"));
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The workspace crates named in the `[dependencies]` of a manifest.
fn workspace_dependencies(manifest: &str) -> Vec<String> {
    let value: toml::Value = toml::from_str(manifest).unwrap();
    let Some(deps) = value.get("dependencies").and_then(|d| d.as_table()) else {
        return Vec::new();
    };
    let names: Vec<&str> = CRATES.iter().map(|(n, _)| *n).collect();
    deps.keys()
        .filter(|k| names.contains(&k.as_str()))
        .cloned()
        .collect()
}

#[test]
fn crates_depend_only_on_lower_crates() {
    let manifests = [
        ("pgdsl-macros", "pgdsl-macros/Cargo.toml"),
        ("grid", "grid/Cargo.toml"),
        ("plant", "plant/Cargo.toml"),
        ("pgdsl", "pgdsl/Cargo.toml"),
        ("systems", "systems/Cargo.toml"),
        ("pgdsl-suite", "Cargo.toml"),
        ("pgdsl-python", "python/Cargo.toml"),
    ];
    for (name, manifest) in manifests {
        let Ok(text) = std::fs::read_to_string(root().join(manifest)) else {
            continue;
        };
        let allowed = CRATES.iter().find(|(n, _)| *n == name).unwrap().1;
        for dep in workspace_dependencies(&text) {
            assert!(allowed.contains(&dep.as_str()), "{name} depends on {dep}");
        }
    }
}

/// The checks can fail: an upward use planted in a scratch tree is found.
#[test]
fn an_upward_use_is_caught() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("layering");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::write(
        dir.join("models/mod.rs"),
        "// crate::analysis in a comment is fine\nuse crate::cases::Case;\nuse crate::models::x;\n",
    )
    .unwrap();
    std::fs::write(dir.join("analysis.rs"), "use crate::models::Excitation;\n").unwrap();
    let problems = upward_uses(&dir);
    assert_eq!(problems, ["models/mod.rs:2: `models` uses `cases`"]);
    assert_eq!(
        workspace_dependencies("[dependencies]\nsystems = { path = \"s\" }\nserde = \"1\"\n"),
        ["systems"]
    );
}
