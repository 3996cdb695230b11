//! The dependency rule of `docs/ARCHITECTURE.md`, checked on the sources: a module imports only
//! from its own layer or the layers below it.
//!
//! | layer | modules |
//! | --- | --- |
//! | core | `model`, `integrator`, `config` |
//! | session | `session` |
//! | analysis and storage | `msg`, `type_hash`, `topics`, `summary`, `analysis`, `output`, `bag`, `report` (in this order) |
//! | shells | `node`, the binaries |
//!
//! Inside the storage layer a module imports only those before it in [`STORAGE_ORDER`]; core
//! and session do no I/O (no files, clocks, threads, processes, sockets or tokio).

use std::path::{Path, PathBuf};

mod cargo_tree;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn layer(module: &str) -> Option<u8> {
    Some(match module {
        "model" | "integrator" | "config" => 0,
        "session" => 1,
        "analysis" | "summary" | "output" | "bag" | "msg" | "report" | "settings" | "topics"
        | "type_hash" => 2,
        "node" => 3,
        _ => return None,
    })
}

const LAYER_NAMES: [&str; 4] = ["core", "session", "analysis and storage", "shells"];

/// The analysis and storage modules, each using only those before it (`docs/ARCHITECTURE.md`):
/// the message layouts, their hashes, what a run publishes, the summary, the analysis, CSV,
/// bags, and the reports on top.
const STORAGE_ORDER: [&str; 9] = [
    "msg",
    "type_hash",
    "settings",
    "topics",
    "summary",
    "analysis",
    "output",
    "bag",
    "report",
];

/// What core and session sources may not name (in code): I/O, clocks, threads, processes and
/// the async runtime.
const NO_IO: [&str; 9] = [
    "std::fs",
    "std::io",
    "std::net",
    "std::process",
    "std::thread",
    "std::env",
    "Instant",
    "SystemTime",
    "tokio",
];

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
            let rank = |m: &str| STORAGE_ORDER.iter().position(|s| *s == m);
            if let (2, Some(mine), Some(theirs)) = (own, rank(module), rank(&used))
                && theirs > mine
            {
                violations.push(format!(
                    "src/{}:{line}: `{module}` uses `crate::{used}`, which comes after it in the storage layer's order ({STORAGE_ORDER:?})",
                    rel.display()
                ));
            }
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

/// Core and session do no I/O, read no clock, start no thread (`docs/ARCHITECTURE.md`).
#[test]
fn core_and_session_do_no_io() {
    let mut files = Vec::new();
    for m in ["model", "integrator", "config", "session"] {
        let dir = Path::new(ROOT).join("src").join(m);
        if dir.is_dir() {
            sources(&dir, &mut files);
        } else {
            files.push(Path::new(ROOT).join(format!("src/{m}.rs")));
        }
    }
    assert!(files.len() > 10, "{} sources", files.len());
    let mut found = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        for (n, hit) in io_uses(&text) {
            found.push(format!("{}:{n}: {hit}", file.display()));
        }
    }
    assert!(
        found.is_empty(),
        "I/O in core or session:\n{}",
        found.join("\n")
    );
}

/// The names of [`NO_IO`] a source uses in code (not in comments), with their line numbers.
fn io_uses(text: &str) -> Vec<(usize, &'static str)> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        for name in NO_IO {
            let whole_word = code.match_indices(name).any(|(i, _)| {
                let before = code[..i].chars().next_back();
                let after = code[i + name.len()..].chars().next();
                !before.is_some_and(|c| c.is_alphanumeric() || c == '_')
                    && !after.is_some_and(|c| c.is_alphanumeric() || c == '_')
            });
            if whole_word {
                found.push((n + 1, name));
            }
        }
    }
    found
}

/// The I/O scan finds what it looks for, in code only.
#[test]
fn the_io_scan_sees_code_but_not_comments_or_longer_names() {
    let found = io_uses(
        "use std::fs;\n// Instant in a comment\nlet t = Instant::now();\nlet InstantRate = 1;",
    );
    assert_eq!(found, [(1, "std::fs"), (3, "Instant")]);
}

/// No two public types (structs, enums, traits, type aliases) of the crate share a name, so
/// that a user reading `Peak` or `Recorder` knows which one is meant (issue 21: there were
/// three `Peak`s).
#[test]
fn no_two_public_types_share_a_name() {
    let mut files = Vec::new();
    sources(&Path::new(ROOT).join("src"), &mut files);
    let mut seen: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        for (n, line) in text.lines().enumerate() {
            let mut words = line.split_whitespace();
            if words.next() != Some("pub") {
                continue;
            }
            let (Some(kind), Some(name)) = (words.next(), words.next()) else {
                continue;
            };
            if ["struct", "enum", "trait", "type"].contains(&kind) {
                let name: String = name
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if name.is_empty() {
                    continue; // a macro's `$name`
                }
                let at = format!("{}:{}", file.strip_prefix(ROOT).unwrap().display(), n + 1);
                seen.entry(name).or_default().push(at);
            }
        }
    }
    assert!(seen.len() > 100, "{} public types", seen.len());
    let shared: Vec<String> = seen
        .iter()
        .filter(|(_, at)| at.len() > 1)
        .map(|(name, at)| format!("{name}: {}", at.join(", ")))
        .collect();
    assert!(
        shared.is_empty(),
        "public types sharing a name:\n{}",
        shared.join("\n")
    );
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

/// Without the default features (`node`, `reports`) the crate builds nothing of DDS, OpenSSL,
/// tokio or plotters: the physics, session, analyses and storage need none of them. (That it
/// compiles so is `run_tests.sh`'s `cargo clippy --no-default-features`.)
#[test]
fn the_core_builds_without_dds_openssl_or_plotters() {
    let tree = |extra: &[&str]| -> Vec<String> {
        let args: Vec<&str> = ["-p", "blade_dynamics", "-e", "normal", "-f", "{p}"]
            .into_iter()
            .chain(extra.iter().copied())
            .collect();
        cargo_tree::cargo_tree(&args)
            .iter()
            .filter_map(|l| l.split_whitespace().next().map(String::from))
            .collect()
    };
    const HEAVY: [&str; 6] = [
        "rustdds",
        "ros2-client",
        "openssl",
        "openssl-sys",
        "tokio",
        "plotters",
    ];
    let core = tree(&["--no-default-features"]);
    let all = tree(&[]);
    assert!(core.iter().any(|p| p == "nalgebra"), "{core:?}");
    let heavy_in_core: Vec<&String> = core
        .iter()
        .filter(|p| HEAVY.contains(&p.as_str()))
        .collect();
    assert!(heavy_in_core.is_empty(), "{heavy_in_core:?}");
    // The check sees them where they are.
    for p in HEAVY {
        assert!(all.iter().any(|q| q == p), "{p} not in the default build");
    }
    assert!(
        core.len() * 2 < all.len(),
        "{} of {} packages",
        core.len(),
        all.len()
    );
}
