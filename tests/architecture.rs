//! The dependency rule of `docs/ARCHITECTURE.md`, checked on the sources: a module imports only
//! from its own layer or the layers below it.
//!
//! | layer | modules |
//! | --- | --- |
//! | core | `model`, `integrator`, `config` |
//! | session | `session` |
//! | analysis and storage | `analysis`, `summary`, `output`, `bag`, `msg`, `report` |
//! | shells | `node`, the binaries |

use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn layer(module: &str) -> Option<u8> {
    Some(match module {
        "model" | "integrator" | "config" => 0,
        "session" => 1,
        "analysis" | "summary" | "output" | "bag" | "msg" | "report" | "topics" | "type_hash" => 2,
        "node" => 3,
        _ => return None,
    })
}

const LAYER_NAMES: [&str; 4] = ["core", "session", "analysis and storage", "shells"];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The crate modules a source names as `crate::MODULE` (in code, not in comments).
fn imports(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                found.push((n + 1, name));
            }
            rest = after;
        }
    }
    found
}

#[test]
fn no_module_imports_from_a_layer_above_its_own() {
    let src = Path::new(ROOT).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files.sort();
    let mut checked = 0;
    let mut violations = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let module = top.trim_end_matches(".rs");
        let Some(own) = layer(module) else {
            // lib.rs and the binaries (shells, which may use everything).
            continue;
        };
        checked += 1;
        let text = std::fs::read_to_string(file).unwrap();
        for (line, used) in imports(&text) {
            match layer(&used) {
                Some(l) if l > own => violations.push(format!(
                    "src/{}:{line}: `{module}` ({}) uses `crate::{used}` ({})",
                    rel.display(),
                    LAYER_NAMES[own as usize],
                    LAYER_NAMES[l as usize]
                )),
                Some(_) => {}
                None => violations.push(format!(
                    "src/{}:{line}: `crate::{used}` is in no layer: add it to docs/ARCHITECTURE.md and this test",
                    rel.display()
                )),
            }
        }
    }
    assert!(checked > 40, "only {checked} sources checked");
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

#[test]
fn every_top_level_module_has_a_layer() {
    let lib = std::fs::read_to_string(Path::new(ROOT).join("src/lib.rs")).unwrap();
    let modules: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|m| m.trim_end_matches(';'))
        .collect();
    assert!(modules.len() >= 10, "{modules:?}");
    for m in modules {
        assert!(layer(m).is_some(), "module `{m}` has no layer");
    }
}

/// The check finds what it looks for (it would pass vacuously otherwise).
#[test]
fn the_import_scan_sees_paths_but_not_comments() {
    let found = imports(
        "use crate::node::msg;\n// crate::bag in a comment\nlet x = crate::session::Session::new(p);",
    );
    assert_eq!(found, [(1, "node".to_string()), (3, "session".to_string())]);
}
