//! The `blade_sim` binary end to end: what `run` writes, exit statuses, messages on bad input
//! (and that nothing is written then), and `params`.

use blade_dynamics::config::ParameterSet;
use blade_dynamics::output::csv_header;
use blade_dynamics::session::BLADE_COLUMNS;
use blade_dynamics::settings::Configuration;
use std::path::Path;
use std::process::{Command, Output};

const SUMMARY_KEYS: [&str; 8] = [
    "max_abs_y1_damped_m",
    "max_abs_y1_undamped_m",
    "normal_load_n",
    "friction_force_n",
    "transitions",
    "steps",
    "ns_per_step",
    "energy_balance_residual",
];

fn blade_sim(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_blade_sim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("blade_sim runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn assert_success(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        text(&out.stdout),
        text(&out.stderr)
    );
}

fn paper_yaml() -> &'static str {
    concat!(env!("CARGO_MANIFEST_DIR"), "/config/paper.yaml")
}

/// The CSV header and the data rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let content = std::fs::read_to_string(path).expect("timeseries.csv is readable");
    let mut lines = content.lines();
    let header = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn assert_summary(json: &serde_json::Value, steps: u64) {
    for key in SUMMARY_KEYS {
        assert!(json.get(key).is_some(), "summary lacks `{key}`: {json}");
    }
    assert_eq!(json["steps"].as_u64(), Some(steps), "{json}");
    assert!(json["ns_per_step"].as_f64().is_some_and(|x| x >= 0.0));
    let damped = json["max_abs_y1_damped_m"]["value"].as_f64().unwrap();
    let undamped = json["max_abs_y1_undamped_m"]["value"].as_f64().unwrap();
    assert!(damped.is_finite() && damped >= 0.0, "{json}");
    assert!(undamped.is_finite() && undamped >= 0.0, "{json}");
    for range in ["normal_load_n", "friction_force_n"] {
        let (min, max) = (
            json[range]["min"].as_f64().unwrap(),
            json[range]["max"].as_f64().unwrap(),
        );
        assert!(min.is_finite() && max.is_finite() && min <= max, "{json}");
    }
    assert!(json["transitions"].is_object(), "{json}");
    let residual = &json["energy_balance_residual"];
    assert!(residual.is_null() || residual.is_f64(), "{json}");
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn run_writes_the_time_series_and_the_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let out = blade_sim(
        &[
            "run",
            "--duration",
            "0.05",
            "--out",
            dir.to_str().unwrap(),
            "--quiet",
        ],
        tmp.path(),
    );
    assert_success(&out);
    assert!(out.stdout.is_empty(), "{}", text(&out.stdout));
    assert!(out.stderr.is_empty(), "--quiet: {}", text(&out.stderr));

    let (header, rows) = read_csv(&dir.join("timeseries.csv"));
    assert_eq!(header, csv_header(BLADE_COLUMNS));
    // 0.05 s / 2e-5 s (the default step) = 2500 steps, and the initial state.
    assert_eq!(rows.len(), 2501);
    assert!(rows.iter().all(|r| r.len() == BLADE_COLUMNS.len()));
    let time = |r: &Vec<String>| r[0].parse::<f64>().unwrap();
    assert_eq!(time(&rows[0]), 0.0);
    assert!(
        (time(&rows[2500]) - 0.05).abs() < 1e-12,
        "{}",
        rows[2500][0]
    );

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
            .expect("summary.json is JSON");
    assert_summary(&summary, 2500);

    assert_eq!(
        files_in(&dir),
        ["parameters.yaml", "summary.json", "timeseries.csv"]
    );
    assert!(files_in(&dir).iter().all(|f| !f.ends_with(".part")));
}

#[test]
fn output_every_thins_the_time_series() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let out = blade_sim(
        &[
            "run",
            "--duration",
            "0.05",
            "-p",
            "integration.output_every:=10",
            "--out",
            dir.to_str().unwrap(),
            "--quiet",
        ],
        tmp.path(),
    );
    assert_success(&out);
    let (header, rows) = read_csv(&dir.join("timeseries.csv"));
    assert_eq!(header, csv_header(BLADE_COLUMNS));
    assert_eq!(rows.len(), 251);
    let t1: f64 = rows[1][0].parse().unwrap();
    assert!((t1 - 2e-4).abs() < 1e-15, "{t1}");
    // The summary still sees every step.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"].as_u64(), Some(2500));
}

#[test]
fn without_out_the_summary_goes_to_stdout_and_no_file_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let out = blade_sim(&["run", "--duration", "0.05", "--quiet"], tmp.path());
    assert_success(&out);
    let summary: serde_json::Value =
        serde_json::from_str(&text(&out.stdout)).expect("stdout is JSON");
    assert_summary(&summary, 2500);
    assert!(
        files_in(tmp.path()).is_empty(),
        "{:?}",
        files_in(tmp.path())
    );
}

#[test]
fn the_paper_file_runs_like_the_defaults() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["run", "--duration", "0.02", "--quiet"];
        args.extend_from_slice(extra);
        let out = blade_sim(&args, tmp.path());
        assert_success(&out);
        let json: serde_json::Value = serde_json::from_str(&text(&out.stdout)).unwrap();
        json
    };
    let defaults = run(&[]);
    let paper = run(&["--params", paper_yaml()]);
    for key in [
        "steps",
        "max_abs_y1_damped_m",
        "max_abs_y1_undamped_m",
        "normal_load_n",
        "friction_force_n",
        "transitions",
    ] {
        assert_eq!(defaults[key], paper[key], "{key}");
    }
}

/// Runs `blade_sim run` with `args` and `--out` at a directory that does not exist yet;
/// asserts exit status 2, that stderr mentions every part of `expected`, and that the output
/// directory was not created.
fn assert_rejected(args: &[&str], expected: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("not_yet");
    // A short run should the input be accepted after all (given first: `args` override it).
    let mut all = vec!["run", "-p", "simulation.duration:=0.01", "--quiet"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    let out = blade_sim(&all, tmp.path());
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: stderr:\n{stderr}");
    assert!(stderr.contains("bad configuration"), "{stderr}");
    for part in expected {
        assert!(
            stderr.contains(part),
            "{args:?}: stderr does not mention `{part}`:\n{stderr}"
        );
    }
    assert!(out.stdout.is_empty(), "{}", text(&out.stdout));
    assert!(!dir.exists(), "{args:?} created {}", dir.display());
    // Nothing else was written either (only the params files a case put there itself).
    assert!(
        files_in(tmp.path()).is_empty(),
        "{args:?} wrote {:?}",
        files_in(tmp.path())
    );
}

#[test]
fn a_value_out_of_range_is_rejected() {
    assert_rejected(
        &["-p", "blade.mass:=-1"],
        &["`blade.mass`", "= -1", "a finite number > 0"],
    );
    assert_rejected(
        &["-p", "damper.mass:=0.06"],
        &[
            "`damper.mass`",
            "0.06",
            "below damper.equivalent_mass",
            "0.059",
        ],
    );
    assert_rejected(
        &["-p", "integration.step:=1e-3"],
        &["`integration.step`", "0.001", "at most", "stiffest mode"],
    );
    assert_rejected(
        &["--duration", "0"],
        &["`simulation.duration`", "= 0.0", "a finite number > 0"],
    );
}

#[test]
fn an_unknown_name_is_rejected_with_a_suggestion() {
    assert_rejected(
        &["-p", "blade.mas:=1"],
        &["unknown parameter `blade.mas`", "did you mean `blade.mass`"],
    );
}

#[test]
fn wrong_types_and_choices_are_rejected() {
    assert_rejected(
        &["-p", "contact.coriolis:=1.5"],
        &["`contact.coriolis`", "double", "1.5", "expected bool"],
    );
    assert_rejected(
        &["-p", "excitation.phase:=sideways"],
        &["`excitation.phase`", "sideways", "one of paper, integrated"],
    );
    assert_rejected(
        &["-p", "integration.output_every:=0"],
        &["`integration.output_every`", "= 0", "an integer >= 1"],
    );
}

#[test]
fn an_override_without_assignment_is_rejected() {
    assert_rejected(&["-p", "foo"], &["`foo`", "name:=value"]);
    assert_rejected(&["-p", ":=1"], &["`:=1`", "name:=value"]);
}

#[test]
fn every_bad_override_is_reported() {
    assert_rejected(
        &[
            "-p",
            "blade.mass:=-1",
            "-p",
            "blade.mas:=1",
            "-p",
            "disc.speed:=fast",
        ],
        &["`blade.mass`", "`blade.mas`", "`disc.speed`", "\"fast\""],
    );
}

#[test]
fn a_missing_params_file_is_rejected() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("nonexistent.yaml");
    assert_rejected(
        &["--params", missing.to_str().unwrap()],
        &["nonexistent.yaml", "cannot read"],
    );
}

#[test]
fn a_params_file_with_bad_values_is_rejected() {
    let params = tempfile::tempdir().unwrap();
    let bad = params.path().join("bad.yaml");
    std::fs::write(
        &bad,
        "/**:\n  ros__parameters:\n    blade:\n      mass: 0.0\n    excitation:\n      phase: sideways\n",
    )
    .unwrap();
    assert_rejected(
        &["--params", bad.to_str().unwrap()],
        &[
            "`blade.mass`",
            "= 0.0",
            "a finite number > 0",
            "`excitation.phase`",
            "sideways",
            "one of paper, integrated",
        ],
    );

    let other_node = params.path().join("other.yaml");
    std::fs::write(
        &other_node,
        "other_node:\n  ros__parameters:\n    blade:\n      mass: 0.6\n",
    )
    .unwrap();
    assert_rejected(
        &["--params", other_node.to_str().unwrap()],
        &[
            "other.yaml",
            "no section for node `/blade_node`",
            "other_node",
        ],
    );

    let not_yaml = params.path().join("broken.yaml");
    std::fs::write(&not_yaml, "/**:\n  ros__parameters: [\n").unwrap();
    assert_rejected(
        &["--params", not_yaml.to_str().unwrap()],
        &["broken.yaml", "not valid YAML"],
    );
}

#[test]
fn params_lists_every_parameter() {
    let tmp = tempfile::tempdir().unwrap();
    let out = blade_sim(&["params"], tmp.path());
    assert_success(&out);
    let stdout = text(&out.stdout);
    for spec in blade_dynamics::settings::Configuration::params() {
        assert!(
            stdout
                .lines()
                .any(|l| l.starts_with(&format!("{} ", spec.name))),
            "`{}` not listed:\n{stdout}",
            spec.name
        );
    }
}

#[test]
fn params_yaml_reads_back_as_the_defaults() {
    let tmp = tempfile::tempdir().unwrap();
    let out = blade_sim(&["params", "--yaml"], tmp.path());
    assert_success(&out);
    let yaml = text(&out.stdout);
    assert!(yaml.starts_with("/**:\n  ros__parameters:\n"), "{yaml}");
    let p = Configuration::default()
        .with_yaml(&yaml, "params --yaml", "/blade_node")
        .unwrap_or_else(|e| panic!("{e}\n{yaml}"));
    assert_eq!(p, Configuration::default());
    // And the binary itself accepts it.
    let file = tmp.path().join("defaults.yaml");
    std::fs::write(&file, &yaml).unwrap();
    let run = blade_sim(
        &[
            "run",
            "--duration",
            "0.001",
            "--quiet",
            "--params",
            file.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert_success(&run);
}

/// What would carry the state beyond what `f64` holds, or the bisection below what it
/// resolves, is refused with the parameter, its value and the bound (issue: holes in the
/// seams, 1 and 2).
#[test]
fn values_that_would_make_the_state_non_finite_or_the_bisection_endless_are_refused() {
    for (args, expected) in [
        (
            &["-p", "excitation.amplitude:=1e300"][..],
            &["`excitation.amplitude` = 1e300", "[0, 1e6]"][..],
        ),
        (
            &["-p", "disc.max_speed:=1e200", "-p", "disc.speed:=1e200"],
            &["`disc.max_speed` = 1e200", "<= 1e5"],
        ),
        // Issue 19: this ran to N = 1.8e304 N and exited 0.
        (
            &["-p", "damper.radius:=1e300"],
            &["`damper.radius` = 1e300", "a finite number in [0, 10]"],
        ),
        (
            &[
                "-p",
                "damper.mass:=1e300",
                "-p",
                "damper.equivalent_mass:=1e301",
            ],
            &[
                "`damper.mass` = 1e300",
                "`damper.equivalent_mass` = 1e301",
                "<= 1e5",
            ],
        ),
        (
            &["-p", "integration.step:=1e-300"],
            &["`integration.step` = 1e-300", ">= 1e-9"],
        ),
        (
            &["-p", "integration.event_tolerance:=1e-21"],
            &[
                "`integration.event_tolerance` = 1e-21",
                "at least 1e-12 integration.step",
            ],
        ),
        (
            &["-p", "disc.ramp_time:=1e-300"],
            &["`disc.ramp_time` = 1e-300", "at least 10 integration steps"],
        ),
        (
            &["-p", "disc.spin_up_time:=1e-6"],
            &[
                "`disc.spin_up_time` = 1e-6",
                "at least 10 integration steps",
            ],
        ),
        (
            &["-p", "excitation.engine_order:=1e6"],
            &["`excitation.engine_order` = 1000000.0", "at most 5.2360e1"],
        ),
        (
            &["--duration", "1e12"],
            &[
                "`simulation.duration` = 1000000000000.0",
                "at most 1e11 integration steps",
            ],
        ),
    ] {
        assert_rejected(args, expected);
    }
}

/// A run whose time series cannot fit on the disk (1e6 s at every step: 5e10 rows, up to
/// 15.5 TB) is refused before it starts, with its size and the free space, and leaves nothing.
#[test]
fn a_run_whose_csv_cannot_fit_is_refused_with_its_size_before_it_starts() {
    let tmp = tempfile::tempdir().unwrap();
    // Relative, inside a directory that does not exist yet: its file system is the working
    // directory's.
    let out = blade_sim(
        &["run", "--duration", "1e6", "--out", "huge/run"],
        tmp.path(),
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("50000000001 rows of at most 310 bytes")
            && stderr.contains("GB free")
            && stderr.contains("integration.output_every"),
        "{stderr}"
    );
    assert!(files_in(tmp.path()).is_empty());
}

/// A run whose state overflows (a step far outside RK4's stable region for the blade's
/// damping, h c1 / m1 = 4e4, which the step bound on the undamped modes lets through) stops
/// with exit 2, the time and the quantity, and leaves nothing behind.
#[test]
fn a_run_that_diverges_exits_2_with_the_time_and_the_quantity_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let bag = tmp.path().join("bag");
    let out = blade_sim(
        &[
            "run",
            "-p",
            "blade.damping:=1e9",
            "--duration",
            "0.01",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
            "--bag",
            bag.to_str().unwrap(),
        ],
        tmp.path(),
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("the simulation diverged at t = ")
            && stderr.contains("nothing was written"),
        "{stderr}"
    );
    assert!(
        [
            "y1 = ",
            "v1 = ",
            "y2 = ",
            "v2 = ",
            "normal_load = ",
            "friction_force = "
        ]
        .iter()
        .any(|q| stderr.contains(q)),
        "{stderr}"
    );
    assert!(
        files_in(tmp.path()).is_empty(),
        "{:?}",
        files_in(tmp.path())
    );
    assert!(!dir.exists() && !bag.exists());
}

/// `--bag` on a directory that exists is bad input (exit 2), refused before the run.
#[test]
fn a_bag_directory_that_exists_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = blade_sim(
        &[
            "run",
            "--duration",
            "0.01",
            "--quiet",
            "--bag",
            tmp.path().to_str().unwrap(),
        ],
        tmp.path(),
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("exists already"), "{stderr}");
}

/// The node's publishing rules do not hold an offline run (it publishes nothing), but they do
/// hold one that writes a bag of what the node would publish.
#[test]
fn an_offline_run_is_not_held_to_the_rules_of_publishing_but_a_bag_is() {
    let tmp = tempfile::tempdir().unwrap();
    let fast = ["-p", "publish_rate:=1e6", "--duration", "0.01", "--quiet"];
    let out = blade_sim(&[&["run"][..], &fast[..]].concat(), tmp.path());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let bag = tmp.path().join("bag");
    let out = blade_sim(
        &[&["run"][..], &fast[..], &["--bag", bag.to_str().unwrap()]].concat(),
        tmp.path(),
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("`publish_rate` = 1000000.0")
            && stderr.contains("at most 1 / integration.step"),
        "{stderr}"
    );
    assert!(!bag.exists());
}

/// The unit suffixes a forced-response column may end in (or a dimensionless name).
fn has_unit(column: &str) -> bool {
    [
        "_m",
        "_n",
        "_s",
        "_rad_s",
        "_j",
        "_share",
        "_difference",
        "error",
        "_steady",
        "periods",
        "remaining",
        "stability",
        "multiplier",
        "_rule",
        "iterations",
        "_of_f0",
        "index",
        "_factor",
        "_points",
    ]
    .iter()
    .any(|u| column.ends_with(u))
}

/// `blade_sim frf` writes the grid of both methods, the curve, the convergence study, the
/// figure and the report, with a unit in every column name; bad settings exit 2, name what was
/// wrong and what is allowed, and write nothing.
#[test]
fn frf_writes_both_methods_with_units_and_refuses_bad_settings() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("frf");
    let o = out.to_str().unwrap();
    let common = [
        "frf",
        "--from",
        "850",
        "--to",
        "1000",
        "--points",
        "3",
        "--curve-points",
        "20",
        "--harmonics",
        "8",
        "-p",
        "excitation.amplitude:=40",
        "-q",
    ];
    let run = blade_sim(
        &[&common[..], &["--up-down", "--out", o]].concat(),
        tmp.path(),
    );
    assert_success(&run);
    for f in [
        "frf.csv",
        "curve.csv",
        "convergence.csv",
        "frf_figure.png",
        "frf_figure.svg",
        "frf_figure.csv",
        "report.md",
        "parameters.yaml",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let (header, rows) = read_csv(&out.join("frf.csv"));
    assert_eq!(rows.len(), 3);
    let unique =
        |h: &[String]| h.iter().collect::<std::collections::BTreeSet<_>>().len() == h.len();
    assert!(unique(&header), "one name per column: {header:?}");
    for c in &header {
        assert!(has_unit(c), "frf.csv column {c} has no unit");
    }
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for r in &rows {
        // Both directions ran, and the balance on the same orbit agrees as well as H = 8
        // allows (seen: 1.2e-2; H = 32 is held to 1e-3 in tests/analysis.rs).
        for d in ["up_", "down_"] {
            let diff: f64 = r[col(&format!("{d}y1_fundamental_difference"))]
                .parse()
                .unwrap();
            assert!(diff < 5e-2, "{d}: {diff}");
        }
    }
    let (curve_header, curve) = read_csv(&out.join("curve.csv"));
    assert!(curve.len() >= 20, "{} curve points", curve.len());
    assert!(curve_header.iter().all(|c| has_unit(c)), "{curve_header:?}");
    assert!(
        unique(&curve_header),
        "one name per column: {curve_header:?}"
    );
    let (_, convergence) = read_csv(&out.join("convergence.csv"));
    assert_eq!(
        convergence.len(),
        14,
        "H = 1..64 at the peak and on the flank"
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("Resonant peak") && report.contains("Floquet"),
        "{report}"
    );

    for (bad, says) in [
        (
            &["--harmonics", "0"][..],
            "invalid value '0' for '--harmonics <HARMONICS>': expected an integer from 1 to 256",
        ),
        (&["--samples", "10"][..], "samples = 10"),
        (
            &["--tolerance", "0"][..],
            "invalid value '0' for '--tolerance <TOLERANCE>': expected a fraction > 0",
        ),
        (
            &["--max-time", "nan"][..],
            "invalid value 'nan' for '--max-time <S>': expected a time in seconds > 0",
        ),
    ] {
        let dir = tmp.path().join("bad");
        let args = [
            &["frf", "--points", "3", "-q"][..],
            bad,
            &["--out", dir.to_str().unwrap()],
        ]
        .concat();
        let r = blade_sim(&args, tmp.path());
        assert_eq!(r.status.code(), Some(2), "{bad:?}: {}", text(&r.stderr));
        assert!(
            text(&r.stderr).contains(says),
            "{bad:?}: {}",
            text(&r.stderr)
        );
        assert!(!dir.exists(), "{bad:?} wrote {}", dir.display());
    }
    let r = blade_sim(&["frf", "--from", "-5", "--to", "900", "-q"], tmp.path());
    assert_eq!(r.status.code(), Some(2));
    assert!(text(&r.stderr).contains("expected two different positive frequencies"));
    let r = blade_sim(&["frf", "--points", "1", "-q"], tmp.path());
    assert_eq!(r.status.code(), Some(2));
    assert!(
        text(&r.stderr).contains(
            "invalid value '1' for '--points <POINTS>': expected an integer from 2 to 100000"
        ),
        "{}",
        text(&r.stderr)
    );
}

/// Runs `args` with `--out` at a directory that does not exist yet (where the command has one)
/// and asserts exit status 2, a message that says every part of `says`, that it is no
/// "unexpected argument" and has no run of more than 20 digits, and that nothing was written.
fn assert_refused(args: &[&str], says: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("not_yet");
    let mut all = args.to_vec();
    if !matches!(args[0], "params") {
        all.extend(["--out", dir.to_str().unwrap()]);
    }
    let out = blade_sim(&all, tmp.path());
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: stderr:\n{stderr}");
    for part in says {
        assert!(stderr.contains(part), "{args:?}: no `{part}` in:\n{stderr}");
    }
    assert!(
        !stderr.contains("unexpected argument"),
        "{args:?}: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    let longest_digits = stderr
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(
        longest_digits <= 20,
        "{args:?}: a number of {longest_digits} digits in {stderr}"
    );
    assert!(
        files_in(tmp.path()).is_empty(),
        "{args:?} wrote {:?}",
        files_in(tmp.path())
    );
}

/// Issue 19: `sweep --points 1000000000` and `paper --points 1000000000` aborted allocating
/// 24 GB, `sweep --points 18446744073709551615` panicked, and negative values were
/// "unexpected argument". Every count option is refused outside its range with the option,
/// the value and the range.
#[test]
fn count_options_outside_their_range_are_refused_with_the_range() {
    let sweep = [
        "sweep",
        "--param",
        "damper.mass",
        "--from",
        "0.04",
        "--to",
        "0.05",
    ];
    for points in ["1000000000", "18446744073709551615", "-3", "0", "1e3"] {
        assert_refused(
            &[&sweep[..], &["--points", points]].concat(),
            &[
                &format!("invalid value '{points}' for '--points <K>'"),
                "expected an integer from 1 to 10000",
            ],
        );
    }
    let many = vec!["0.05"; 10_001].join(",");
    assert_refused(
        &["sweep", "--param", "damper.mass", "--values", &many],
        &["--values: 10001 values; a sweep has at most 10000 points"],
    );
    for (args, says) in [
        (
            &["paper", "--points", "1000000000"][..],
            "'--points <POINTS>': expected an integer from 2 to 10000",
        ),
        (
            &["frf", "--points", "-1"],
            "'--points <POINTS>': expected an integer from 2 to 100000",
        ),
        (
            &["frf", "--curve-points", "18446744073709551616"],
            "'--curve-points <CURVE_POINTS>': expected an integer from 2 to 100000",
        ),
        (
            &["frf", "--samples", "65537"],
            "'--samples <SAMPLES>': expected an integer from 0 to 65536",
        ),
        (
            &["frf", "--harmonics", "-8"],
            "'--harmonics <HARMONICS>': expected an integer from 1 to 256",
        ),
        (
            &[
                "design",
                "--param",
                "damper.mass",
                "--from",
                "0.01",
                "--to",
                "0.1",
                "--points",
                "100000",
            ],
            "'--points <POINTS>': expected an integer from 2 to 10000",
        ),
    ] {
        assert_refused(args, &[says]);
    }
}

/// Issue 19: `frf --max-time 1e9` ran unbounded, negative numbers were "unexpected argument",
/// and a frequency of 1e300 was echoed with 301 digits. Times, thresholds and ranges are
/// refused with their range, negative values included, and numbers are echoed short.
#[test]
fn time_threshold_and_range_options_are_bounded_and_take_negative_values() {
    for (args, says) in [
        (
            &["frf", "--max-time", "1e9"][..],
            &["invalid value '1e9' for '--max-time <S>'", "at most 3600"][..],
        ),
        (
            &["frf", "--max-time", "-60"],
            &["invalid value '-60' for '--max-time <S>'"],
        ),
        (
            &["frf", "--tolerance", "-1e-6"],
            &[
                "invalid value '-1e-6' for '--tolerance <TOLERANCE>'",
                "at most 1",
            ],
        ),
        (
            &[
                "sweep",
                "--param",
                "damper.mass",
                "--values",
                "0.05",
                "--flag",
                "-0.5",
            ],
            &[
                "invalid value '-0.5' for '--flag <FLAG>'",
                "strictly between 0 and 1",
            ],
        ),
        (
            &["analyze", "nowhere", "--flag", "1.5"],
            &["'--flag <FLAG>'"],
        ),
        (
            &["run", "--duration", "-1e-3"],
            &["`simulation.duration` = -0.001", "a finite number > 0"],
        ),
        (
            &[
                "sweep",
                "--param",
                "blade.mass",
                "--values",
                "-1,0.5",
                "--flag",
                "2",
            ],
            &["'--flag <FLAG>'"],
        ),
        (
            &["frf", "--from", "1e300", "--to", "2e300"],
            &[
                "--from 1e300 --to 2e300: expected two different positive frequencies (rad/s) \
                  from 0.314",
                "to 157079.6",
            ],
        ),
        (
            &["frf", "--from", "-1e300", "--to", "900"],
            &["--from -1e300 --to 900: expected two different positive frequencies"],
        ),
        (
            &["frf", "--sweep", "speed", "--from", "100", "--to", "4000"],
            &["disc speeds (rad/s)", "to 3000", "at most disc.max_speed"],
        ),
        (
            &[
                "design",
                "--param",
                "damper.mass",
                "--from",
                "0.01",
                "--to",
                "0.1",
                "--range-from",
                "1e-300",
                "--range-to",
                "900",
            ],
            &["--range-from 1e-300 --range-to 900: expected two different positive frequencies"],
        ),
    ] {
        assert_refused(args, says);
    }
}

/// Issue 19: 60 000 nested parentheses in `--link` overflowed the stack.
#[test]
fn a_link_nested_too_deep_or_too_long_is_refused_with_the_limit() {
    let deep = format!(
        "damper.equivalent_mass={}damper.mass{}",
        "(".repeat(65),
        ")".repeat(65)
    );
    let long = format!("damper.equivalent_mass={}1", "-".repeat(100_000));
    let power = format!("damper.equivalent_mass={}", vec!["2"; 40_000].join("^"));
    let sweep = [
        "sweep",
        "--param",
        "damper.mass",
        "--values",
        "0.05",
        "--link",
    ];
    assert_refused(
        &[&sweep[..], &[&deep]].concat(),
        &["nested more than 64 deep"],
    );
    assert_refused(
        &[&sweep[..], &[&long]].concat(),
        &["100001 characters long; at most 1024 are accepted"],
    );
    assert_refused(
        &[&sweep[..], &[&power]].concat(),
        &["79999 characters long; at most 1024 are accepted"],
    );
}

/// `blade_sim design` writes one row per parameter value with the peak, states the optimum,
/// and refuses a parameter that is not a number.
#[test]
fn design_states_the_optimum_and_refuses_a_non_numeric_parameter() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("design");
    let run = blade_sim(
        &[
            "design",
            "--param",
            "damper.mass",
            "--from",
            "0.05",
            "--to",
            "0.12",
            "--points",
            "3",
            "--link",
            "damper.equivalent_mass=damper.mass+0.009",
            "--curve-points",
            "20",
            "--harmonics",
            "8",
            "-p",
            "excitation.amplitude:=40",
            "--no-checks",
            "-q",
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert_success(&run);
    let (header, rows) = read_csv(&out.join("design.csv"));
    assert_eq!(rows.len(), 3);
    assert_eq!(header[1], "damper.mass");
    assert_eq!(header[2], "damper.equivalent_mass");
    for c in &header[3..] {
        assert!(has_unit(c), "design.csv column {c} has no unit");
    }
    let peak = header
        .iter()
        .position(|h| h == "peak_y1_fundamental_m")
        .unwrap();
    for r in &rows {
        let a: f64 = r[peak].parse().unwrap();
        assert!(a > 1e-5 && a < 1e-2, "{a}");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("Optimum: damper.mass = "), "{report}");
    assert!(out.join("design_figure.svg").exists());
    for (param, says) in [("disc.profile", "must be a number"), ("no.such", "no.such")] {
        let r = blade_sim(
            &[
                "design", "--param", param, "--from", "1", "--to", "2", "--points", "3", "-q",
            ],
            tmp.path(),
        );
        assert_eq!(r.status.code(), Some(2), "{param}: {}", text(&r.stderr));
        assert!(
            text(&r.stderr).contains(says),
            "{param}: {}",
            text(&r.stderr)
        );
    }
}

/// Issue 19: `analyze` of a bag whose 4th MCAP record has the length 0xFFFF_FFFF_FFFF_FFFF
/// panicked inside the `mcap` crate. It is bad input: exit 2, a message naming the file, no
/// panic output.
#[test]
fn a_bag_with_a_record_length_past_its_end_is_refused_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let made = blade_sim(
        &["run", "--duration", "0.05", "--bag", "bag", "--quiet"],
        tmp.path(),
    );
    assert_success(&made);
    let file = tmp.path().join("bag").join("bag_0.mcap");
    let mut bytes = std::fs::read(&file).unwrap();
    // Records after the 8-byte magic: opcode (1 byte), length (u64 LE), body.
    let mut at = 8;
    for _ in 0..3 {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap());
        at += 9 + len as usize;
    }
    bytes[at + 1..at + 9].copy_from_slice(&u64::MAX.to_le_bytes());
    std::fs::write(&file, &bytes).unwrap();
    for target in ["bag", "bag/bag_0.mcap"] {
        let out = blade_sim(&["analyze", target], tmp.path());
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{target}: {stderr}");
        assert!(
            stderr.contains("bag_0.mcap: MCAP: the MCAP reader failed on this file")
                && stderr.contains("the file is damaged"),
            "{target}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{target}: {stderr}");
    }
    assert!(!tmp.path().join("bag").join("analysis").exists());
}

/// Issue 19: SIGINT, SIGTERM or SIGHUP during `run --out DIR --bag BAG` left
/// `timeseries.csv.part` and an unfinished bag. The run stops, removes both (and the directory
/// it made), says so, and exits with 128 + the signal's number.
#[test]
fn a_stop_signal_during_a_run_removes_its_partial_outputs() {
    for (signal, name, status) in [
        ("INT", "SIGINT", 130),
        ("TERM", "SIGTERM", 143),
        ("HUP", "SIGHUP", 129),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let (out_dir, bag) = (tmp.path().join("out"), tmp.path().join("bag"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_blade_sim"))
            .args([
                "run",
                "--duration",
                "1e4",
                "-p",
                "integration.output_every:=100000",
            ])
            .args(["--out", "out", "--bag", "bag", "-q"])
            .current_dir(tmp.path())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Signalled once it is writing both (polled, at most 60 s).
        let part = out_dir.join("timeseries.csv.part");
        let mut waited = 0;
        while !(part.exists() && bag.join("metadata.yaml").exists()) && waited < 6000 {
            assert!(
                child.try_wait().unwrap().is_none(),
                "{name}: the run ended early"
            );
            std::thread::sleep(std::time::Duration::from_millis(10));
            waited += 1;
        }
        assert!(
            part.exists(),
            "{name}: the run never wrote {}",
            part.display()
        );
        let killed = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let out = child.wait_with_output().unwrap();
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(status), "{name}: {stderr}");
        assert!(
            stderr.contains(&format!("interrupted by {name} at t = "))
                && stderr.contains("the partial outputs were removed, nothing was written"),
            "{name}: {stderr}"
        );
        assert!(
            files_in(tmp.path()).is_empty(),
            "{name} left {:?}",
            files_in(tmp.path())
        );
    }
}

/// Issue 19: a full disk mid-write left a partial output set. A write that fails, during the
/// run or after it, removes every output of that run (the bag, the CSV and the small files)
/// and names the file that failed. /dev/full stands for the full disk.
#[test]
fn a_failed_write_removes_the_outputs_of_the_run_and_names_the_file() {
    for (part, named) in [
        (
            "timeseries.csv.part",
            "timeseries.csv: No space left on device",
        ),
        ("summary.json.part", "summary.json: No space left on device"),
        (
            "parameters.yaml.part",
            "parameters.yaml: No space left on device",
        ),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        std::fs::create_dir(&dir).unwrap();
        std::os::unix::fs::symlink("/dev/full", dir.join(part)).unwrap();
        // 0.2 s: 10 001 rows, past the CSV's 1 MiB buffer, so its write fails mid-run.
        let out = blade_sim(
            &[
                "run",
                "--duration",
                "0.2",
                "--out",
                "out",
                "--bag",
                "bag",
                "-q",
            ],
            tmp.path(),
        );
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{part}: {stderr}");
        assert!(stderr.contains(named), "{part}: {stderr}");
        assert!(stderr.contains("nothing was written"), "{part}: {stderr}");
        assert_eq!(files_in(tmp.path()), ["out"], "{part}");
        assert!(
            files_in(&dir).is_empty(),
            "{part}: left {:?}",
            files_in(&dir)
        );
    }
}

/// Issue 19: the I/O errors of `analyze`, `sweep`, `frf` and `paper` did not name the path.
#[test]
fn io_errors_of_every_command_name_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("file"), "").unwrap();
    let quick = [
        "-q",
        "-p",
        "disc.profile:=constant",
        "-p",
        "blade.damping:=40.0",
    ];
    let under_a_file = "file/out";
    let sweep = [
        &[
            "sweep",
            "--param",
            "damper.mass",
            "--values",
            "0.05",
            "--duration",
            "1.2",
        ][..],
        &quick,
    ]
    .concat();
    let frf = [
        "frf",
        "--points",
        "2",
        "--no-time-domain",
        "--curve-points",
        "20",
        "--harmonics",
        "4",
        "-q",
    ];
    for args in [
        &[&sweep[..], &["--out", under_a_file]].concat()[..],
        &[&frf[..], &["--out", under_a_file]].concat(),
        &["paper", "-q", "--out", under_a_file],
    ] {
        let out = blade_sim(args, tmp.path());
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("blade_sim: file/out: "),
            "{args:?}: {stderr}"
        );
    }
    // A write that fails names its file (the .part of frf.csv and sweep.csv on a full disk).
    for (args, dir, file) in [
        (&frf[..], "frf", "frf.csv"),
        (&sweep[..], "sweep", "sweep.csv"),
    ] {
        std::fs::create_dir(tmp.path().join(dir)).unwrap();
        std::os::unix::fs::symlink(
            "/dev/full",
            tmp.path().join(dir).join(format!("{file}.part")),
        )
        .unwrap();
        let out = blade_sim(&[args, &["--out", dir]].concat(), tmp.path());
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains(&format!("{dir}/{file}: No space left on device")),
            "{args:?}: {stderr}"
        );
        assert!(!tmp.path().join(dir).join(format!("{file}.part")).exists());
    }
    // analyze: its output directory under a file, and a full disk for analysis.json.
    let made = blade_sim(
        &[&["run", "--duration", "1.5", "--out", "run"][..], &quick].concat(),
        tmp.path(),
    );
    assert_success(&made);
    let out = blade_sim(
        &["analyze", "run", "--no-plots", "--out", under_a_file],
        tmp.path(),
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("blade_sim: file/out: "),
        "{}",
        text(&out.stderr)
    );
    std::fs::create_dir(tmp.path().join("a")).unwrap();
    std::os::unix::fs::symlink("/dev/full", tmp.path().join("a/analysis.json.part")).unwrap();
    let out = blade_sim(&["analyze", "run", "--no-plots", "--out", "a"], tmp.path());
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("a/analysis.json: No space left on device"),
        "{}",
        text(&out.stderr)
    );
}

/// Issue 19: `sweep` exited 0 when every point failed. It lists each point's error, says that
/// every point failed, writes nothing and exits 1; a sweep with one good point still succeeds.
#[test]
fn a_sweep_whose_every_point_fails_exits_1_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = blade_sim(
        &[
            "sweep",
            "--param",
            "damper.mass",
            "--values",
            "0.07,0.08",
            "-q",
            "--out",
            "out",
        ],
        tmp.path(),
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("point 0 (0.07): parameters rejected"),
        "{stderr}"
    );
    assert!(
        stderr.contains("point 1 (0.08): parameters rejected"),
        "{stderr}"
    );
    assert!(
        stderr.contains(
            "every point of the sweep failed (2 of 2; each is listed above), nothing was written"
        ),
        "{stderr}"
    );
    assert!(out.stdout.is_empty());
    assert!(
        files_in(tmp.path()).is_empty(),
        "{:?}",
        files_in(tmp.path())
    );
}

/// Issue 19: `blade_sim params | head` panicked on the broken pipe. Every command that prints
/// to stdout ends quietly, status 0, when its reader is gone.
#[test]
fn a_closed_stdout_ends_every_command_quietly() {
    let tmp = tempfile::tempdir().unwrap();
    let quick = [
        "-q",
        "-p",
        "disc.profile:=constant",
        "-p",
        "blade.damping:=40.0",
    ];
    let made = blade_sim(
        &[&["run", "--duration", "1.5", "--out", "run"][..], &quick].concat(),
        tmp.path(),
    );
    assert_success(&made);
    let sweep = [
        &[
            "sweep",
            "--param",
            "damper.mass",
            "--values",
            "0.05",
            "--duration",
            "1.2",
        ][..],
        &quick,
    ]
    .concat();
    for args in [
        &["params"][..],
        &["params", "--yaml"],
        &["params", "--markdown"],
        &["run", "--duration", "0.01", "-q"],
        &[
            "frf",
            "--points",
            "2",
            "--no-time-domain",
            "--curve-points",
            "20",
            "--harmonics",
            "4",
            "-q",
        ],
        &["analyze", "run", "--no-plots"],
        &sweep,
    ] {
        // A pipe whose reader is closed before the command starts: its first write fails.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = Command::new(env!("CARGO_BIN_EXE_blade_sim"))
            .args(args)
            .current_dir(tmp.path())
            .stdout(writer)
            .stderr(std::process::Stdio::piped())
            .output()
            .unwrap();
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("panicked") && !stderr.contains("Broken pipe"),
            "{args:?}: {stderr}"
        );
    }
    // A bag written beside the printed summary is whole and stays.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(env!("CARGO_BIN_EXE_blade_sim"))
        .args(["run", "--duration", "0.01", "--bag", "bag", "-q"])
        .current_dir(tmp.path())
        .stdout(writer)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(tmp.path().join("bag/metadata.yaml").exists());
}

/// Issue 19: `--params /dev/zero` read 2 GiB before it was refused, and a 50 MB file was
/// loaded (3.4 GB). Both are refused after at most 1 MiB, naming the file, its size and the
/// limit; so are a NUL byte and a second document; and a file of many errors prints twenty.
#[test]
fn params_files_are_bounded_one_document_of_text() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("big.yaml"), "#".repeat(2 << 20)).unwrap();
    let mut unknown = String::from("/**:\n  ros__parameters:\n");
    for i in 0..5000 {
        unknown.push_str(&format!("    no_such_{i}: 1\n"));
    }
    std::fs::write(tmp.path().join("unknown.yaml"), unknown).unwrap();
    std::fs::write(
        tmp.path().join("nul.yaml"),
        "/**:\n  ros__parameters:\n    blade.mass: 0.5\0\n",
    )
    .unwrap();
    std::fs::write(
        tmp.path().join("two.yaml"),
        "/**:\n  ros__parameters: {}\n---\n/**:\n  ros__parameters: {}\n",
    )
    .unwrap();
    let at = |f: &str| tmp.path().join(f).to_str().unwrap().to_string();
    for (file, says) in [
        (
            "/dev/zero".to_string(),
            "/dev/zero: more than 1048576 bytes; a parameters file may hold at most 1048576 bytes (1 MiB)",
        ),
        (
            at("big.yaml"),
            "big.yaml: 2097152 bytes; a parameters file may hold at most 1048576 bytes (1 MiB)",
        ),
        (
            at("nul.yaml"),
            "nul.yaml: line 3, column 20: the character U+0000 (NUL) is not allowed in YAML",
        ),
        (at("two.yaml"), "two.yaml: line 3: a second YAML document"),
    ] {
        assert_rejected(&["--params", &file], &[says]);
    }
    let tmp2 = tempfile::tempdir().unwrap();
    let out = blade_sim(
        &[
            "run",
            "--params",
            tmp.path().join("unknown.yaml").to_str().unwrap(),
            "--out",
            "x",
        ],
        tmp2.path(),
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(
        stderr
            .lines()
            .filter(|l| l.contains("unknown parameter"))
            .count(),
        20,
        "{stderr}"
    );
    assert!(
        stderr.contains("… and 4980 more errors (the first 20 are listed)"),
        "{stderr}"
    );
    assert!(stderr.len() < 4000, "{} bytes", stderr.len());
}

/// `disc modes`: one row per nodal diameter 0 … N/2, diameter 0 stuck being the single blade's
/// stuck modes and the free blades the cyclic chain's closed form; with --out the CSV, the
/// diagram and the parameters; a disc of one blade, or a negative coupling, refused with
/// what is allowed.
#[test]
fn disc_modes_tabulates_every_nodal_diameter() {
    let tmp = tempfile::tempdir().unwrap();
    let kc = 8e4;
    let modes = [
        "disc",
        "modes",
        "-p",
        "disc.blades:=24",
        "-p",
        "disc.coupling_stiffness:=8e4",
    ];
    let out = blade_sim(&modes, tmp.path());
    assert_success(&out);
    let stdout = text(&out.stdout);
    let mut lines = stdout.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, blade_dynamics::report::disc::MODES_COLUMNS);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 13);
    let model = blade_dynamics::Parameters::default().model();
    let single = model.stuck_mode_frequencies();
    assert!((rows[0][1] - single[0]).abs() < 1e-9 * single[0]);
    assert!((rows[0][2] - single[1]).abs() < 1e-9 * single[1]);
    for (n, row) in rows.iter().enumerate() {
        assert_eq!(row[0], n as f64);
        let s = (std::f64::consts::PI * n as f64 / 24.0).sin();
        let chain = ((model.blade.stiffness + 4.0 * kc * s * s) / model.blade.mass).sqrt();
        let free = [row[3], row[4]];
        assert!(
            free.iter().any(|w| (w - chain).abs() < 1e-9 * chain),
            "n = {n}: {free:?} against the chain's {chain}"
        );
    }
    let dir = tmp.path().join("modes");
    let out = blade_sim(
        &[&modes[..], &["-q", "--out", dir.to_str().unwrap()]].concat(),
        tmp.path(),
    );
    assert_success(&out);
    for f in ["modes.csv", "modes.png", "modes.svg", "parameters.yaml"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    for (args, says) in [
        (
            ["-p", "disc.blades:=1", "-p", "disc.coupling_stiffness:=1"],
            "at least 2 blades",
        ),
        (
            [
                "-p",
                "disc.blades:=1025",
                "-p",
                "disc.coupling_stiffness:=1",
            ],
            "an integer from 1 to 1024",
        ),
        (
            ["-p", "disc.blades:=24", "-p", "disc.coupling_stiffness:=-1"],
            "disc.coupling_stiffness",
        ),
    ] {
        let out = blade_sim(&[&["disc", "modes"][..], &args[..]].concat(), tmp.path());
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            text(&out.stderr).contains(says),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
}

/// `blade_sim disc run`: a file per blade with the table's columns, the summary (per-blade
/// peaks, the worst blade), the figures and the parameters; one blade is the single blade's
/// run (the same peaks); the single-blade commands refuse a disc, saying where it runs.
#[test]
fn disc_run_writes_every_blade_and_the_worst() {
    use blade_dynamics::output::csv_header;
    use blade_dynamics::session::SECTOR_COLUMNS;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("disc");
    let short = ["--duration", "0.5", "-p", "integration.output_every:=50"];
    let at_speed = ["-p", "disc.profile:=constant", "--duration", "1.5"];
    let out = blade_sim(
        &[
            &["disc", "run", "-q", "--out", dir.to_str().unwrap()][..],
            &short[..],
            &["-p", "disc.blades:=6", "-p", "disc.coupling_stiffness:=2e4"],
            &["-p", "mistuning.scatter:=0.03", "-p", "mistuning.seed:=4"],
        ]
        .concat(),
        tmp.path(),
    );
    assert_success(&out);
    for j in 0..6 {
        let path = dir.join(format!("blades/blade_{j:03}.csv"));
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap().split(',').collect::<Vec<_>>(),
            csv_header(SECTOR_COLUMNS)
        );
        assert_eq!(lines.count(), 501, "{}", path.display());
    }
    assert!(!dir.join("blades/blade_006.csv").exists());
    for f in [
        "summary.json",
        "parameters.yaml",
        "envelopes.png",
        "travelling_wave.svg",
        "loops.png",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let per_blade = summary["per_blade"].as_array().unwrap();
    assert_eq!(per_blade.len(), 6);
    let peaks: Vec<f64> = per_blade
        .iter()
        .map(|b| b["max_abs_y1_damped_m"]["value"].as_f64().unwrap())
        .collect();
    let worst = summary["worst_blade"].as_u64().unwrap() as usize;
    assert!(peaks.iter().all(|p| *p <= peaks[worst]));
    assert!(
        peaks.iter().any(|p| *p < peaks[worst]),
        "mistuned: the blades differ"
    );
    assert_eq!(
        summary["max_abs_y1_damped_m"]["value"].as_f64(),
        Some(peaks[worst])
    );
    assert_eq!(
        summary["nodal_diameter"].as_u64(),
        Some(1),
        "EO 1 on 6 blades"
    );
    // Its analysis, blade by blade (the run ends in the spin-up: t0 is refused, by name).
    let analyze = blade_sim(&["disc", "analyze", dir.to_str().unwrap()], tmp.path());
    assert_eq!(analyze.status.code(), Some(2));
    assert!(
        text(&analyze.stderr).contains("blade_000.csv"),
        "{}",
        text(&analyze.stderr)
    );
    // At constant speed the analysis has a steady state: t0 and the rates of every blade.
    let steady = tmp.path().join("steady");
    let steady_bag = tmp.path().join("steady_bag");
    let out = blade_sim(
        &[
            &["disc", "run", "-q", "--out", steady.to_str().unwrap()][..],
            &["--bag", steady_bag.to_str().unwrap()],
            &at_speed[..],
            &["-p", "integration.output_every:=5", "-p", "disc.blades:=4"],
            &["-p", "blade.damping:=20.0"],
        ]
        .concat(),
        tmp.path(),
    );
    assert_success(&out);
    let analyze = blade_sim(&["disc", "analyze", steady.to_str().unwrap()], tmp.path());
    assert_success(&analyze);
    let table = text(&analyze.stdout);
    let mut lines = table.lines();
    assert_eq!(
        lines.next().unwrap().split(',').collect::<Vec<_>>(),
        blade_dynamics::report::disc::ANALYSIS_COLUMNS
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4);
    for (j, r) in rows.iter().enumerate() {
        assert_eq!(r[0], j.to_string());
        let t0: f64 = r[1].parse().unwrap();
        assert!(t0 > 0.0 && t0 < 1.5, "blade {j}: t0 {t0}");
        let a_ds: f64 = r[5].parse().unwrap();
        assert!(a_ds.is_finite(), "blade {j}: A_ds {a_ds}");
    }
    assert!(steady.join("analysis/disc_analysis.json").is_file());
    // The same run's bag (what the disc node records, at batch.sample_rate = every fifth
    // step, the CSV's output_every): the same analysis, to round-off.
    let from_bag = blade_sim(
        &["disc", "analyze", steady_bag.to_str().unwrap()],
        tmp.path(),
    );
    assert_success(&from_bag);
    assert!(
        text(&from_bag.stderr)
            .contains("bag: 15001 samples per blade from 151 messages on /disc_state_batch"),
        "{}",
        text(&from_bag.stderr)
    );
    let bag_table = text(&from_bag.stdout);
    let bag_rows: Vec<Vec<&str>> = bag_table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(bag_rows.len(), 4);
    for (r, b) in rows.iter().zip(&bag_rows) {
        for (x, y) in r.iter().zip(b) {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(1e-12),
                "{r:?} from the CSV, {b:?} from the bag"
            );
        }
    }
    assert!(steady_bag.join("analysis/disc_analysis.csv").is_file());
    // The single blade's analysis says where a disc's bag goes.
    let wrong = blade_sim(&["analyze", steady_bag.to_str().unwrap()], tmp.path());
    assert_eq!(wrong.status.code(), Some(2));
    assert!(
        text(&wrong.stderr).contains("blade_sim disc analyze"),
        "{}",
        text(&wrong.stderr)
    );
    // --bag: refused for the single sector, for disc modes and for a directory that exists,
    // before anything runs.
    for (extra, said) in [
        (
            &["disc", "run", "-p", "disc.blades:=1"][..],
            "needs at least 2 blades",
        ),
        (
            &["disc", "modes", "-p", "disc.blades:=4"][..],
            "--bag is for disc run",
        ),
        (
            &["disc", "run", "-p", "disc.blades:=4"][..],
            "exists already",
        ),
    ] {
        let out = blade_sim(
            &[extra, &["-q", "--bag", steady_bag.to_str().unwrap()]].concat(),
            tmp.path(),
        );
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        assert!(
            text(&out.stderr).contains(said),
            "{extra:?}: {}",
            text(&out.stderr)
        );
    }
    // A figure that cannot be written (a directory in its place): every output of the run is
    // removed, and the directory is left as it was.
    let taken = tmp.path().join("taken");
    std::fs::create_dir_all(taken.join("loops.png")).unwrap();
    let out = blade_sim(
        &[
            &["disc", "run", "-q", "--out", taken.to_str().unwrap()][..],
            &short[..],
            &["-p", "disc.blades:=3"],
        ]
        .concat(),
        tmp.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let e = text(&out.stderr);
    assert!(
        e.contains("loops.png") && e.contains("outputs were removed"),
        "{e}"
    );
    let left: Vec<_> = std::fs::read_dir(&taken)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["loops.png"], "only what was there before");
    // One blade: the single blade's run.
    let one = blade_sim(
        &[&["disc", "run", "-q"][..], &short[..]].concat(),
        tmp.path(),
    );
    assert_success(&one);
    let single = blade_sim(&[&["run", "-q"][..], &short[..]].concat(), tmp.path());
    assert_success(&single);
    let (one, single): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&one.stdout).unwrap(),
        serde_json::from_slice(&single.stdout).unwrap(),
    );
    let (a, b) = (
        one["max_abs_y1_damped_m"]["value"].as_f64().unwrap(),
        single["max_abs_y1_damped_m"]["value"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-12 * b, "{a} against {b}");
    let nowhere = tmp.path().join("nowhere");
    let nowhere = nowhere.to_str().unwrap();
    for command in [
        &["run"][..],
        &["paper", "--out", nowhere],
        &["sweep", "--param", "blade.mass", "--values", "0.5,0.6"],
        &["frf"],
        &[
            "design",
            "--param",
            "contact.friction_coefficient",
            "--from",
            "0.1",
            "--to",
            "0.5",
        ],
    ] {
        let out = blade_sim(&[command, &["-p", "disc.blades:=24"]].concat(), tmp.path());
        assert_eq!(out.status.code(), Some(2), "{command:?}");
        let e = text(&out.stderr);
        assert!(
            e.contains("disc.blades = 24") && e.contains("blade_sim disc run"),
            "{command:?}: {e}"
        );
        assert!(!Path::new(nowhere).exists());
    }
}

/// `disc mistuning` to convergence: its files, a 95 % quantile under Whitehead's bound and
/// converged by its own criterion; four shards merged (in any order) are one run of all their
/// samples, file for file, byte for byte; the worst sample's parameters run in the time domain;
/// bad input is refused before anything is written.
#[test]
fn disc_mistuning_converges_and_its_shards_merge_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let disc = [
        "-p",
        "disc.blades:=24",
        "-p",
        "disc.coupling_stiffness:=2e4",
        "-p",
        "mistuning.scatter:=0.02",
    ];
    let study = tmp.path().join("study");
    let out = blade_sim(
        &[
            &["disc", "mistuning", "--out", study.to_str().unwrap()][..],
            &disc,
        ]
        .concat(),
        tmp.path(),
    );
    assert_success(&out);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(study.join("summary.json")).unwrap())
            .unwrap();
    let q95 = summary["af"]["q95"].as_f64().unwrap();
    let sd = summary["af"]["q95_bootstrap_sd"].as_f64().unwrap();
    assert_eq!(
        summary["converged"],
        serde_json::Value::Bool(true),
        "{summary}"
    );
    assert!(3.0 * sd < 0.05 * q95, "{summary}");
    assert!(
        q95 > 1.0 && summary["af"]["max"].as_f64().unwrap() < 2.9495,
        "{summary}"
    );
    assert_eq!(
        summary["whitehead_bound"].as_f64(),
        Some((1.0 + 24f64.sqrt()) / 2.0)
    );
    let rows = std::fs::read_to_string(study.join("samples.csv")).unwrap();
    assert_eq!(
        rows.lines().count() as u64,
        summary["samples"].as_u64().unwrap() + 1
    );
    let worst = study.join("worst.yaml");
    let rerun = blade_sim(
        &[
            "disc",
            "run",
            "-q",
            "--params",
            worst.to_str().unwrap(),
            "--duration",
            "0.05",
        ],
        tmp.path(),
    );
    assert_success(&rerun);
    // Four shards, merged in another order, against one run.
    let mut shards = Vec::new();
    for k in 0..4 {
        let dir = tmp.path().join(format!("shard{k}"));
        let shard = format!("{k}/4");
        let out = blade_sim(
            &[
                &[
                    "disc",
                    "mistuning",
                    "-q",
                    "--samples",
                    "120",
                    "--shard",
                    &shard,
                ][..],
                &["--points", "500", "--out", dir.to_str().unwrap()],
                &disc,
            ]
            .concat(),
            tmp.path(),
        );
        assert_success(&out);
        shards.push(dir);
    }
    let whole = tmp.path().join("whole");
    let out = blade_sim(
        &[
            &[
                "disc",
                "mistuning",
                "-q",
                "--samples",
                "120",
                "--points",
                "500",
            ][..],
            &["--out", whole.to_str().unwrap()],
            &disc,
        ]
        .concat(),
        tmp.path(),
    );
    assert_success(&out);
    let merged = tmp.path().join("merged");
    let order = [&shards[2], &shards[0], &shards[3], &shards[1]];
    let args: Vec<&str> = ["disc", "merge"]
        .into_iter()
        .chain(order.iter().map(|p| p.to_str().unwrap()))
        .chain(["--out", merged.to_str().unwrap()])
        .collect();
    assert_success(&blade_sim(&args, tmp.path()));
    for f in [
        "samples.csv",
        "summary.json",
        "study.json",
        "worst.yaml",
        "parameters.yaml",
    ] {
        assert_eq!(
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(merged.join(f)).unwrap(),
            "{f} of the merged shards"
        );
    }
    // Refusals, each naming what is wrong, nothing written.
    let nowhere = tmp.path().join("nowhere");
    let nowhere = nowhere.to_str().unwrap();
    for (args, said) in [
        (&["-p", "disc.blades:=1"][..], "at least 2 blades"),
        (&["-p", "disc.blades:=8"][..], "mistuning.scatter = 0"),
        (
            &[
                "--shard",
                "1/4",
                "-p",
                "disc.blades:=8",
                "-p",
                "mistuning.scatter:=0.02",
            ][..],
            "--shard needs --samples",
        ),
        (&["--shard", "4/4"][..], "0 <= K < M"),
        (&["--band", "900:800"][..], "0 < FROM < TO"),
        (&["--samples", "0"][..], "an integer from 1"),
        (&["--loss-factor", "-1"][..], "a loss factor > 0"),
    ] {
        let out = blade_sim(
            &[&["disc", "mistuning", "--out", nowhere][..], args].concat(),
            tmp.path(),
        );
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            text(&out.stderr).contains(said),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(!Path::new(nowhere).exists());
    }
    let missing: Vec<&str> = ["disc", "merge"]
        .into_iter()
        .chain(shards[..3].iter().map(|p| p.to_str().unwrap()))
        .chain(["--out", nowhere])
        .collect();
    let out = blade_sim(&missing, tmp.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("shards [3] of 4 are missing"),
        "{}",
        text(&out.stderr)
    );
    // A sweep over the coupling: a row and a point per value, under Whitehead's bound.
    let sweep = tmp.path().join("sweep");
    let out = blade_sim(
        &[
            &[
                "disc",
                "mistuning",
                "-q",
                "--sweep",
                "coupling:1e-3:1:3",
                "--samples",
                "40",
            ][..],
            &[
                "--points",
                "400",
                "--loss-factor",
                "0.002",
                "--out",
                sweep.to_str().unwrap(),
            ],
            &disc,
        ]
        .concat(),
        tmp.path(),
    );
    assert_success(&out);
    let table = std::fs::read_to_string(sweep.join("sweep.csv")).unwrap();
    let rows: Vec<Vec<f64>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    for (r, kc) in rows.iter().zip([1e-3, 1e-1 / 3.162_277_660_168_379_5, 1.0]) {
        assert!((r[0] - kc).abs() < 1e-9 * kc, "{r:?}");
        assert_eq!(r[1], r[0] * 4e5);
        assert!(r[3] >= 1.0 && r[5] <= (1.0 + 24f64.sqrt()) / 2.0, "{r:?}");
    }
    assert!(sweep.join("af_sweep.png").is_file() && sweep.join("af_sweep.svg").is_file());
    let out = blade_sim(
        &[
            "disc",
            "mistuning",
            "--sweep",
            "coupling:0:1:3",
            "--out",
            nowhere,
        ],
        tmp.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("0 < FROM < TO <= 1000"),
        "{}",
        text(&out.stderr)
    );
    let foreign: Vec<&str> = [
        "disc",
        "merge",
        shards[0].to_str().unwrap(),
        study.to_str().unwrap(),
        "--out",
        nowhere,
    ]
    .into();
    let out = blade_sim(&foreign, tmp.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("not a shard"),
        "{}",
        text(&out.stderr)
    );
    assert!(!Path::new(nowhere).exists());
}

/// Issue 23: `disc frf` continues the disc's forced response with friction. Over the full
/// annulus a tuned disc carries the travelling wave (every blade's amplitude the same to 1e-8
/// at every point) and peaks where its cyclic sector does (AF = 1 within 1e-3); mistuned, its
/// worst blade peaks above the tuned disc's, and --floquet gives most points their multipliers. Bad input is refused with
/// the reason and nothing written.
#[test]
fn disc_frf_continues_the_disc_with_friction_and_refuses_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let disc = [
        "-p",
        "disc.blades:=4",
        "-p",
        "disc.coupling_stiffness:=8e4",
        "-p",
        "excitation.amplitude:=40",
        "-p",
        "excitation.engine_order:=1",
    ];
    let curve = [
        "--from",
        "900",
        "--to",
        "1300",
        "--curve-points",
        "30",
        "--harmonics",
        "4",
    ];
    let run = |name: &str, extra: &[&str]| {
        let dir = tmp.path().join(name);
        let out = blade_sim(
            &[
                &["disc", "frf", "--out", dir.to_str().unwrap()][..],
                &disc,
                &curve,
                extra,
            ]
            .concat(),
            tmp.path(),
        );
        assert_success(&out);
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        for f in [
            "frf.csv",
            "tuned.csv",
            "frf.png",
            "frf.svg",
            "parameters.yaml",
        ] {
            assert!(dir.join(f).exists(), "{name}: {f}");
        }
        (dir, summary)
    };
    let (_, tuned) = run("tuned", &[]);
    assert_eq!(tuned["reduction"], "cyclic");
    let (dir, full) = run("full", &["--full-annulus"]);
    assert_eq!(full["reduction"], "full annulus");
    // The tuned disc over the full annulus against its cyclic sector: the peaks of two
    // continuations (their points differ).
    let af = full["amplification_factor"].as_f64().unwrap();
    assert!((af - 1.0).abs() < 1e-3, "{full}");
    let (header, rows) = read_csv(&dir.join("frf.csv"));
    let blades: Vec<usize> = (0..4)
        .map(|j| {
            header
                .iter()
                .position(|h| *h == format!("blade_{j:03}_y1_m"))
                .unwrap()
        })
        .collect();
    assert!(rows.len() >= 30);
    for row in &rows {
        let a: Vec<f64> = blades.iter().map(|&c| row[c].parse().unwrap()).collect();
        let spread = a.iter().fold(0.0_f64, |m, x| m.max((x - a[0]).abs())) / a[0];
        assert!(spread < 1e-8, "travelling wave: {a:?}");
    }
    let (dir, mistuned) = run(
        "mistuned",
        &[
            "-p",
            "mistuning.scatter:=0.03",
            "--floquet",
            "--time-domain",
            "5",
        ],
    );
    let af = mistuned["amplification_factor"].as_f64().unwrap();
    assert!(af > 1.01 && af < 3.0, "{mistuned}");
    // --floquet: every point's largest multiplier where the section does not graze a
    // transition, and the stability it says.
    let (header, rows) = read_csv(&dir.join("frf.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (largest, stable) = (col("largest_multiplier"), col("stable_floquet"));
    let found: Vec<f64> = rows
        .iter()
        .filter_map(|r| r[largest].parse().ok())
        .collect();
    assert!(found.len() * 2 > rows.len(), "most points have multipliers");
    // This curve has no fold and its time domain settles from both sides: every point with
    // multipliers is stable (seen with H = 16 in docs/disc.md, here at H = 4).
    for r in &rows {
        if let Ok(m) = r[largest].parse::<f64>() {
            assert!(m > 0.0 && m < 1.0, "largest multiplier {m}");
            assert_eq!(r[stable], "true");
        }
    }
    // --time-domain 5: each point steady, swept up and down; at the range's ends (where the
    // continued curve has its first and last points) the worst blade's amplitude is the
    // balance's to the H = 4 balance's own accuracy.
    let worst = col("worst_y1_m");
    let ends = [&rows[0], &rows[rows.len() - 1]].map(|r| r[worst].parse::<f64>().unwrap());
    let (th, tr) = read_csv(&dir.join("time_domain.csv"));
    assert_eq!(tr.len(), 10, "5 points up and 5 down");
    let tcol = |name: &str| th.iter().position(|h| h == name).unwrap();
    for r in &tr {
        let remaining: f64 = r[tcol("remaining")].parse().unwrap();
        assert!(remaining < 1e-6, "steady: {r:?}");
        assert_eq!(r[tcol("steady")], "true");
        let w: f64 = r[tcol("excitation_frequency_rad_s")].parse().unwrap();
        let a: f64 = r[tcol("worst_y1_m")].parse().unwrap();
        let end = if w == 900.0 {
            Some(ends[0])
        } else if w == 1300.0 {
            Some(ends[1])
        } else {
            None
        };
        if let Some(e) = end {
            assert!((a - e).abs() < 1e-2 * e, "Ω = {w}: time {a}, balance {e}");
        }
    }
    for (args, expected) in [
        (&["-p", "disc.blades:=1"][..], "at least 2 blades"),
        (
            &["-p", "excitation.engine_order:=1.5"][..],
            "-1 takes EO mod N",
        ),
        (&["--from", "0", "--to", "1000"][..], "--from 0 --to 1000"),
        (
            &["--harmonics", "0"][..],
            "invalid value '0' for '--harmonics",
        ),
    ] {
        let dir = tmp.path().join("refused");
        let all = [
            &["disc", "frf", "--out", dir.to_str().unwrap()][..],
            &disc,
            args,
        ]
        .concat();
        let out = blade_sim(&all, tmp.path());
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!dir.exists(), "{args:?} wrote its directory");
    }
}

/// Issue 23: `disc mistuning --friction`, AF with the dampers. Every sample is the full
/// annulus continued by harmonic balance; two shards merged equal one run byte for byte; the
/// worst sample reruns in the time domain; --friction with --loss-factor is refused.
#[test]
fn disc_mistuning_with_friction_samples_the_full_annulus_and_its_shards_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let disc = [
        "-p",
        "disc.blades:=4",
        "-p",
        "disc.coupling_stiffness:=8e4",
        "-p",
        "mistuning.scatter:=0.03",
        "-p",
        "excitation.amplitude:=40",
        "-p",
        "excitation.engine_order:=1",
    ];
    let study = [
        "disc",
        "mistuning",
        "-q",
        "--friction",
        "--harmonics",
        "2",
        "--points",
        "20",
        "--band",
        "850:1300",
        "--samples",
        "6",
    ];
    let run = |name: &str, extra: &[&str]| {
        let dir = tmp.path().join(name);
        let out = blade_sim(
            &[&study[..], extra, &["--out", dir.to_str().unwrap()], &disc].concat(),
            tmp.path(),
        );
        assert_success(&out);
        dir
    };
    let whole = run("whole", &[]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["samples"].as_u64(), Some(6), "{summary}");
    let (lo, hi) = (
        summary["af"]["min"].as_f64().unwrap(),
        summary["af"]["max"].as_f64().unwrap(),
    );
    assert!(lo > 0.5 && hi > 1.0 && hi < 3.0, "{summary}");
    let definition = std::fs::read_to_string(whole.join("study.json")).unwrap();
    assert!(definition.contains("\"friction\""), "{definition}");
    let shards: Vec<_> = (0..2)
        .map(|k| run(&format!("shard{k}"), &["--shard", &format!("{k}/2")]))
        .collect();
    let merged = tmp.path().join("merged");
    let args: Vec<&str> = ["disc", "merge"]
        .into_iter()
        .chain(shards.iter().rev().map(|p| p.to_str().unwrap()))
        .chain(["--out", merged.to_str().unwrap()])
        .collect();
    assert_success(&blade_sim(&args, tmp.path()));
    for f in ["samples.csv", "summary.json", "study.json", "worst.yaml"] {
        assert_eq!(
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(merged.join(f)).unwrap(),
            "{f} of the merged shards"
        );
    }
    let worst = whole.join("worst.yaml");
    assert_success(&blade_sim(
        &[
            "disc",
            "run",
            "-q",
            "--params",
            worst.to_str().unwrap(),
            "--duration",
            "0.05",
        ],
        tmp.path(),
    ));
    let out = blade_sim(
        &[&study[..], &["--loss-factor", "0.01"], &disc].concat(),
        tmp.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("--loss-factor"),
        "{}",
        text(&out.stderr)
    );
    let out = blade_sim(
        &[
            &[
                "disc",
                "mistuning",
                "--friction",
                "--points",
                "100000",
                "--samples",
                "2",
            ][..],
            &disc,
        ]
        .concat(),
        tmp.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("a sample's memory bounded"), "{stderr}");
}
