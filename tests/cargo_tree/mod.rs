//! `cargo tree` of this workspace, offline (`--frozen`), one line a package as `-f` formats it
//! (the `(*)` of a repeated package dropped): for the tests that check what builds
//! (`tests/architecture.rs`, `tests/readme.rs`).

use std::process::Command;

/// The lines of `cargo tree --frozen --prefix none ARGS`.
pub fn cargo_tree(args: &[&str]) -> Vec<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(&cargo)
        .args(["tree", "--frozen", "--prefix", "none"])
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo tree {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.trim_end_matches(" (*)").to_string())
        .collect()
}
