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

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!(
            "usage: blade_node [--ros-args [-p name:=value]... [--params-file FILE]... [-r __ns:=/ns] [-r __node:=name] [-r from:=to]...]"
        );
        println!("parameters: `blade_sim params`; topics: README.md");
        return ExitCode::SUCCESS;
    }
    let cfg = match NodeConfig::from_args(args, std::env::var("ROS_DOMAIN_ID").ok(), |f| {
        std::fs::read_to_string(f)
    }) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("blade_node: {e}");
            return ExitCode::from(2);
        }
    };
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
