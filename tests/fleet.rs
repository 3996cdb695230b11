//! A fleet of blades (`launch_scripts/fleet.sh`, as `fleet.launch.py` starts it): one node per
//! blade in its own namespace, each mistuned from the seed, all on one disc speed command
//! topic, against a Cyclone DDS peer. Runs in a private network namespace (see node_wire.rs).

use blade_dynamics::config::{ParameterSet, Parameters, Value};
use blade_dynamics::integrator::Simulation;
use serde_json::Value as Json;
use std::path::Path;
use std::process::Command;

mod common;
use common::{ROOT, exclusive, inside_netns};

/// Three blades from `fleet.sh 3 --seed 5 --scatter 0.03`: each publishes under
/// /disc/blade_NN exactly what the core computes for its own mistuning (so the scatter is
/// the seed's, blade by blade), the blades differ, and one command on /disc/disc_speed_cmd
/// moves every disc speed to the target.
#[test]
fn a_fleet_of_mistuned_blades_shares_one_disc_speed_command() {
    if !inside_netns("a_fleet_of_mistuned_blades_shares_one_disc_speed_command") {
        return;
    }
    let _dds = exclusive();
    let dir = tempfile::tempdir().unwrap();
    let (json, log) = (dir.path().join("peer.json"), dir.path().join("fleet.log"));
    let args = "-p disc.profile:=constant -p real_time_factor:=2.0 -p disc.ramp_time:=0.5";
    let script = format!(
        "{root}/launch_scripts/fleet.sh 3 --seed 5 --scatter 0.03 -- {args} 2>{log} & FLEET=$!; \
         python3 {root}/tests/wire/fleet_peer.py 3 20.0 300.0 >{json}; PEER=$?; \
         kill -TERM $FLEET; wait $FLEET; FLEET_RC=$?; \
         [ $PEER -eq 0 ] || {{ echo peer failed >&2; exit 1; }}; exit $FLEET_RC",
        root = ROOT,
        log = log.display(),
        json = json.display(),
    );
    let status = Command::new("bash")
        .args(["-c", &script])
        .env("ROS_DOMAIN_ID", "31")
        // The test's own binary: a `cargo build` inside `cargo test` would wait for its lock.
        .env("BLADE_NODE", env!("CARGO_BIN_EXE_blade_node"))
        .status()
        .expect("bash");
    let fleet_log = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(
        status.success(),
        "fleet or peer failed: {status}\n{fleet_log}"
    );
    let out: Json = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let sent = out["sent_at"].as_array().expect("the command was sent");
    let blades = out["blades"].as_array().unwrap();
    assert_eq!(blades.len(), 3);
    let mut mistuned = Vec::new();
    for (i, samples) in blades.iter().enumerate() {
        let samples = samples.as_array().unwrap();
        assert!(samples.len() > 100, "blade {i}: {} samples", samples.len());
        // Before the command: the core's samples for this blade's mistuning, exactly.
        let p = Parameters::default()
            .with_values([
                ("disc.profile", &Value::String("constant".into())),
                ("mistuning.scatter", &Value::Double(0.03)),
                ("mistuning.seed", &Value::Integer(5)),
                ("mistuning.blade", &Value::Integer(i as i64)),
            ])
            .unwrap();
        let mut sim = Simulation::new(p.model(), p.drive(), p.integration());
        let before = sent[i].as_f64().unwrap();
        let mut checked = 0;
        for s in samples.iter().map(|s| s.as_array().unwrap()) {
            let t = s[0].as_f64().unwrap();
            if t > before - 0.05 {
                break;
            }
            let step = (t / 2e-5).round() as u64;
            while sim.steps() < step {
                sim.step();
            }
            assert_eq!(
                s[1].as_f64().unwrap(),
                sim.sample().y1,
                "blade {i} y1 at t = {t}"
            );
            checked += 1;
        }
        assert!(checked > 20, "blade {i}: {checked} samples compared");
        mistuned.push(p);
        // After it: the disc of every blade reaches the commanded 300 rad/s.
        let last = samples.last().unwrap().as_array().unwrap();
        assert!(
            (last[2].as_f64().unwrap() - 300.0).abs() < 1e-9,
            "blade {i}: disc speed {} at t = {}",
            last[2],
            last[0]
        );
    }
    // The blades are mistuned: no two respond alike (y1 of each at t = 1 s).
    let at_1s: Vec<f64> = mistuned
        .iter()
        .map(|p: &Parameters| {
            let mut sim = Simulation::new(p.model(), p.drive(), p.integration());
            while sim.steps() < 50_000 {
                sim.step();
            }
            sim.sample().y1
        })
        .collect();
    assert!(
        at_1s[0] != at_1s[1] && at_1s[1] != at_1s[2] && at_1s[0] != at_1s[2],
        "{at_1s:?}"
    );
    for i in 0..3 {
        let ns = format!("/disc/blade_0{i}");
        assert!(
            fleet_log.contains(&ns),
            "blade {i} started in {ns}:\n{fleet_log}"
        );
    }
}

/// The launch file declares the fleet's arguments and gives every node its namespace, its
/// blade index and the shared command topic (checked by reading it: there is no ROS 2 here).
#[test]
fn the_fleet_launch_file_describes_the_same_fleet() {
    let text =
        std::fs::read_to_string(Path::new(ROOT).join("launch_scripts/fleet.launch.py")).unwrap();
    let out = Command::new("python3")
        .arg("-c")
        .arg("import ast,sys; ast.parse(open(sys.argv[1]).read())")
        .arg(Path::new(ROOT).join("launch_scripts/fleet.launch.py"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for needle in [
        "DeclareLaunchArgument('blades'",
        "DeclareLaunchArgument('first'",
        "DeclareLaunchArgument('count'",
        "DeclareLaunchArgument('seed'",
        "DeclareLaunchArgument('scatter'",
        "f'{DISC_NAMESPACE}/blade_{i:02d}'",
        "'mistuning.blade': i",
        "'mistuning.seed'",
        "'mistuning.scatter'",
        "('disc_speed_cmd', f'{DISC_NAMESPACE}/disc_speed_cmd')",
        "'publish_clock': i == 0",
    ] {
        assert!(text.contains(needle), "fleet.launch.py lacks {needle}");
    }
    // Every parameter it sets exists.
    for name in [
        "mistuning.scatter",
        "mistuning.seed",
        "mistuning.blade",
        "publish_rate",
        "real_time_factor",
        "publish_clock",
    ] {
        assert!(
            blade_dynamics::settings::Configuration::spec(name).is_some(),
            "{name}"
        );
    }
}
