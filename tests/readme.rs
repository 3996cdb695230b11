//! The parameter table of `docs/parameters.md` is the output of `blade_sim params --markdown`,
//! and every document the README links to exists.

use std::process::Command;

#[test]
fn readme_parameter_table_matches_the_parameters() {
    let out = Command::new(env!("CARGO_BIN_EXE_blade_sim"))
        .args(["params", "--markdown"])
        .output()
        .expect("blade_sim runs");
    assert!(out.status.success());
    let table = String::from_utf8(out.stdout).expect("UTF-8");
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/parameters.md"))
        .expect("docs/parameters.md");
    assert!(
        doc.contains(table.trim_end()),
        "docs/parameters.md's table is out of date; paste `blade_sim params --markdown`:\n{table}"
    );
}

#[test]
fn every_document_the_readme_links_to_exists() {
    let root = env!("CARGO_MANIFEST_DIR");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).expect("README.md");
    let mut links = 0;
    for part in readme.split("](").skip(1) {
        let target = part.split(')').next().unwrap_or("");
        let file = target.split('#').next().unwrap_or("");
        if file.is_empty() || file.starts_with("http") {
            continue;
        }
        links += 1;
        assert!(
            std::path::Path::new(root).join(file).exists(),
            "README.md links to {target}, which does not exist"
        );
    }
    assert!(links >= 8, "{links} links");
}
