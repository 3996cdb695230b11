//! `blade_node`: the ROS 2 node. Runs the paper's default configuration with no arguments and
//! honours the ROS 2 command line:
//!
//! ```text
//! launch_scripts/netns.sh cargo run --release --bin blade_node -- --ros-args -p excitation.amplitude:=600
//! ros2 topic echo /state            # in another terminal on the same network
//! ros2 param set /blade_node excitation.amplitude 500.0
//! ```
//!
//! Exit status: 0 after SIGINT/SIGTERM, 2 on bad arguments or configuration, 1 if DDS fails.

use blade_dynamics::node::{self, NodeConfig, StartError};
use std::process::ExitCode;

/// Takes `--record DIR` (or `--record=DIR`) out of the arguments before `--ros-args`.
fn take_record(args: &mut Vec<String>) -> Result<Option<String>, String> {
    let end = args
        .iter()
        .position(|a| a == "--ros-args")
        .unwrap_or(args.len());
    let Some(i) = args[..end]
        .iter()
        .position(|a| a == "--record" || a.starts_with("--record="))
    else {
        return Ok(None);
    };
    let a = args.remove(i);
    if let Some(dir) = a.strip_prefix("--record=") {
        return Ok(Some(dir.to_string()));
    }
    if i < end - 1 && !args[i].starts_with("--") {
        return Ok(Some(args.remove(i)));
    }
    Err("--record needs a directory: --record DIR (a new rosbag2 directory)".into())
}

fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!(
            "usage: blade_node [--record DIR] [--ros-args [-p name:=value]... [--params-file FILE]... [-r __ns:=/ns] [-r __node:=name] [-r from:=to]...]"
        );
        println!(
            "  --record DIR   record every topic to a new rosbag2 (MCAP) directory DIR from the start"
        );
        println!("parameters: `blade_sim params`; topics and services: README.md");
        return ExitCode::SUCCESS;
    }
    let record = match take_record(&mut args) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("blade_node: {e}");
            return ExitCode::from(2);
        }
    };
    let mut cfg = match NodeConfig::from_args(args, std::env::var("ROS_DOMAIN_ID").ok(), |f| {
        std::fs::read_to_string(f)
    }) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("blade_node: {e}");
            return ExitCode::from(2);
        }
    };
    if let Some(dir) = record {
        cfg.parameters.record.path = dir;
        cfg.parameters.record.enabled = true;
    }
    if cfg.parameters.record.enabled {
        let dir = node::services::Controller::next_bag_dir(&cfg.parameters, &cfg.fqn());
        if dir.exists() {
            eprintln!(
                "blade_node: record.path {}: exists already; a recording needs a new directory",
                dir.display()
            );
            return ExitCode::from(2);
        }
    }
    match node::run(cfg) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e @ StartError::Dds(_)) => {
            eprintln!("blade_node: {e}");
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("blade_node: {e}");
            ExitCode::from(2)
        }
    }
}
