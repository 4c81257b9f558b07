//! The built `pgdsl` binary, run from the repository root as a user would.

use std::process::{Command, Output};

/// Runs `pgdsl args` in the repository root and returns its exit status and output.
pub fn pgdsl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgdsl"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

/// Runs `pgdsl args`, asserts that it succeeded (showing its stderr and stdout if not), and
/// returns its stdout.
pub fn ok(args: &[&str]) -> String {
    let o = pgdsl(args);
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "pgdsl {args:?} failed:\n{err}\n{out}");
    out.into_owned()
}

/// A fresh, empty scratch directory `<target tmp>/<group>/<name>` for one test.
pub fn scratch(group: &str, name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A path as a command-line argument (the scratch paths are UTF-8).
pub fn s(p: &std::path::Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}
