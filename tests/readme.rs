//! The README's parameter table is the output of `blade_sim params --markdown`.

use std::process::Command;

#[test]
fn readme_parameter_table_matches_the_parameters() {
    let out = Command::new(env!("CARGO_BIN_EXE_blade_sim"))
        .args(["params", "--markdown"])
        .output()
        .expect("blade_sim runs");
    assert!(out.status.success());
    let table = String::from_utf8(out.stdout).expect("UTF-8");
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    assert!(
        readme.contains(table.trim_end()),
        "README.md's parameter table is out of date; paste `blade_sim params --markdown`:\n{table}"
    );
}
