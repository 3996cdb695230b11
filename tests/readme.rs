//! The parameter table of `docs/parameters.md` is the output of `blade_sim params --markdown`,
//! and every document the README links to exists.

use std::process::Command;

mod cargo_tree;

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

/// The commands of the README's `sh` blocks, one per line (`\` continuations joined, comments
/// cut).
fn readme_commands() -> Vec<String> {
    let root = env!("CARGO_MANIFEST_DIR");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).expect("README.md");
    let mut commands = Vec::new();
    let mut in_sh = false;
    let mut pending = String::new();
    for line in readme.lines() {
        if line.starts_with("```") {
            in_sh = line == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        // A `#` after a blank starts a comment (none of the commands quotes one).
        let code = line.split(" # ").next().unwrap_or("").trim_end();
        if let Some(head) = code.strip_suffix('\\') {
            pending.push_str(head);
            continue;
        }
        pending.push_str(code);
        let command = pending.split_whitespace().collect::<Vec<_>>().join(" ");
        pending.clear();
        if !command.is_empty() {
            commands.push(command);
        }
    }
    commands
}

/// Every command the README shows runs as written on a fresh clone (issue 20): it names no
/// build output (a fresh clone has no `target/`), every file of the repository it names exists
/// (scripts executable), a Python peer comes after `setup_ros.sh` and `ros_env.sh` on its line
/// (the venv it needs), and the offline tool's commands are run here, with this build's
/// `blade_sim` (`BLADE_SIM`, so that no cargo runs under cargo). The `ros2` lines need ros2cli,
/// which is not installable here (docs/node.md says what rclpy proved of them instead); the
/// node's commands run until Ctrl-C, and the node tests run the node the way they do.
#[test]
fn every_readme_command_runs_as_written_on_a_fresh_clone() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let commands = readme_commands();
    // The offline commands write under out/: here in a directory of their own, which has the
    // project's launch_scripts/ and config/, so that a user's out/ is left alone.
    let work = tempfile::tempdir().unwrap();
    for dir in ["launch_scripts", "config"] {
        std::os::unix::fs::symlink(root.join(dir), work.path().join(dir)).unwrap();
    }
    let (mut ros2, mut ran) = (0, 0);
    for c in &commands {
        if c.starts_with("ros2 ") {
            ros2 += 1;
            continue;
        }
        assert!(!c.contains("target/"), "a fresh clone has no target/: {c}");
        for word in c.split(|ch: char| " ';&|()".contains(ch)) {
            let prefixes = ["launch_scripts/", "tests/", "examples/", "config/", "docs/"];
            if !prefixes.iter().any(|p| word.starts_with(p)) {
                continue;
            }
            let path = root.join(word);
            assert!(path.exists(), "{word} (in `{c}`) does not exist");
            // A script that is run, not sourced (`. launch_scripts/ros_env.sh`).
            if word.ends_with(".sh") && !c.contains(&format!(". {word}")) {
                use std::os::unix::fs::PermissionsExt;
                let mode = path.metadata().unwrap().permissions().mode();
                assert!(mode & 0o111 != 0, "{word} is not executable");
            }
        }
        if let Some(python) = c.find("python3 ") {
            for needed in ["launch_scripts/setup_ros.sh", ". launch_scripts/ros_env.sh"] {
                assert!(
                    c.find(needed).is_some_and(|at| at < python),
                    "`{c}`: a Python peer needs `{needed}` first on a fresh clone"
                );
            }
        }
        if c.starts_with("launch_scripts/blade_sim.sh ")
            || c.starts_with("launch_scripts/blade_sim_run.sh")
        {
            let out = Command::new("bash")
                .args(["-c", c])
                .current_dir(work.path())
                .env("BLADE_SIM", env!("CARGO_BIN_EXE_blade_sim"))
                .output()
                .expect("bash runs");
            assert!(
                out.status.success(),
                "`{c}` failed:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
            ran += 1;
        }
    }
    assert!(ros2 >= 8, "{ros2} ros2 lines in {commands:?}");
    assert!(ran >= 7, "{ran} offline commands run of {commands:?}");
}

/// `launch_scripts/blade_node.sh` after `launch_scripts/run_tests.sh` (the README's two
/// commands) builds nothing new: a dependency built with other features for the tests than for
/// `cargo build` (a dev-dependency enabling one) would be built twice, and with it everything
/// above it (issue 20: serde's `alloc`, minutes of silent building). Every package of the
/// normal build has the same features in the build of the tests, which builds the vendored
/// crates' unit tests with ours (`run_tests.sh`'s `TEST_PACKAGES`, with their dev-dependencies).
#[test]
fn the_build_after_the_tests_reuses_theirs() {
    let script = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/launch_scripts/run_tests.sh"
    ))
    .unwrap();
    let packages: Vec<&str> = script
        .lines()
        .find_map(|l| l.strip_prefix("TEST_PACKAGES=("))
        .and_then(|l| l.strip_suffix(')'))
        .expect("TEST_PACKAGES=(...) in run_tests.sh")
        .split_whitespace()
        .collect();
    assert!(packages.contains(&"blade_dynamics"), "{packages:?}");
    let tree = |packages: &[&str], edges: &[&str]| -> std::collections::BTreeSet<String> {
        let args: Vec<&str> = packages
            .iter()
            .copied()
            .chain(["-f", "{p} {f}"])
            .chain(edges.iter().copied())
            .collect();
        cargo_tree::cargo_tree(&args).into_iter().collect()
    };
    let normal = tree(&["-p", "blade_dynamics"], &["-e", "no-dev"]);
    let with_dev = tree(&packages, &[]);
    let differing: Vec<&String> = normal.difference(&with_dev).collect();
    assert!(normal.len() > 100, "{} packages", normal.len());
    assert!(
        differing.is_empty(),
        "features that differ with the dev-dependencies (enable them in [dependencies]): {differing:?}"
    );
}
