//! `blade_node`: the ROS 2 node. Runs the paper's default configuration with no arguments and
//! honours the ROS 2 command line:
//!
//! ```text
//! launch_scripts/netns.sh cargo run --release --bin blade_node -- --ros-args -p excitation.amplitude:=600
//! ros2 topic echo /state            # in another terminal on the same network
//! ros2 param set /blade_node excitation.amplitude 500.0
//! ```
//!
//! Exit status: 0 after SIGINT/SIGTERM, 2 on bad arguments or configuration (a DDS Security
//! setup that cannot be used among them), 1 if DDS fails, 101 if any thread panicked.

use blade_dynamics::config::{ParameterSet, Value};
use blade_dynamics::node::{self, NodeConfig, StartError};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Takes node option `--NAME VALUE` (or `--NAME=VALUE`) out of the arguments before
/// `--ros-args`.
fn take_option(args: &mut Vec<String>, name: &str, what: &str) -> Result<Option<String>, String> {
    let end = args
        .iter()
        .position(|a| a == "--ros-args")
        .unwrap_or(args.len());
    let flag = format!("--{name}");
    let with_value = format!("--{name}=");
    let Some(i) = args[..end]
        .iter()
        .position(|a| *a == flag || a.starts_with(&with_value))
    else {
        return Ok(None);
    };
    let a = args.remove(i);
    if let Some(v) = a.strip_prefix(&with_value) {
        return Ok(Some(v.to_string()));
    }
    if i < end - 1 && !args[i].starts_with("--") {
        return Ok(Some(args.remove(i)));
    }
    Err(format!(
        "{flag} needs {what}: {flag} {}",
        what.to_uppercase()
    ))
}

/// The recording directory and the first recording's `record.path` from `--record-dir` and
/// `--record`: an absolute `--record` path without `--record-dir` records into its parent.
fn record_options(
    record_dir: Option<String>,
    record: Option<String>,
) -> Result<(PathBuf, Option<String>), String> {
    let (dir, record) = match (record_dir, record) {
        (None, Some(r)) if Path::new(&r).is_absolute() => {
            let path = Path::new(&r);
            match (path.parent(), path.file_name()) {
                (Some(parent), Some(name)) => (
                    Some(parent.to_string_lossy().into_owned()),
                    Some(name.to_string_lossy().into_owned()),
                ),
                _ => return Err(format!("--record {r:?}: not a directory name")),
            }
        }
        other => other,
    };
    let dir = match dir {
        None => PathBuf::new(),
        Some(d) => {
            let canonical = std::fs::canonicalize(&d).map_err(|e| {
                format!("--record-dir {d:?}: {e}; it must be an existing directory")
            })?;
            if !canonical.is_dir() {
                return Err(format!("--record-dir {d:?}: not a directory"));
            }
            canonical
        }
    };
    Ok((dir, record))
}

/// A panic in any thread ends the node with exit status 101 once the panic is printed. The
/// DDS event loop, Discovery and the simulation run on threads of their own: before, a panic
/// in one of them (a hostile NACK_FRAG's index out of bounds) left a process that published
/// nothing, answered nothing and exited 0 on SIGINT, so a supervisor saw nothing wrong.
fn exit_on_panic() {
    let print = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        print(info);
        eprintln!("blade_node: a thread panicked; exiting with status 101");
        std::process::exit(101);
    }));
}

fn main() -> ExitCode {
    exit_on_panic();
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!(
            "usage: blade_node [--record-dir DIR] [--record BAG] [--ros-args [-p name:=value]... [--params-file FILE]... [-r __ns:=/ns] [-r __node:=name] [-r from:=to]... [--enclave ENCLAVE]]"
        );
        println!(
            "  --record-dir DIR  the directory recordings are confined to (default: the working directory); record.path is relative to it"
        );
        println!(
            "  --record BAG      record every topic to a new rosbag2 (MCAP) directory BAG in it from the start (an absolute BAG without --record-dir: records into its parent)"
        );
        println!(
            "  DDS Security (SROS2): ROS_SECURITY_ENABLE=true, ROS_SECURITY_KEYSTORE=DIR, ROS_SECURITY_STRATEGY=Enforce, and the enclave from --enclave or ROS_SECURITY_ENCLAVE_OVERRIDE (launch_scripts/keystore.sh makes a keystore)"
        );
        println!("parameters: `blade_sim params`; topics and services: docs/node.md");
        return ExitCode::SUCCESS;
    }
    let options = take_option(&mut args, "record-dir", "a directory")
        .and_then(|dir| Ok((dir, take_option(&mut args, "record", "a directory")?)))
        .and_then(|(dir, record)| record_options(dir, record));
    let (record_dir, record) = match options {
        Ok(r) => r,
        Err(e) => {
            eprintln!("blade_node: {e}");
            return ExitCode::from(2);
        }
    };
    let mut cfg = match NodeConfig::from_args(
        args,
        |v| std::env::var(v).ok(),
        |f| std::fs::File::open(f).and_then(blade_dynamics::output::read_parameters),
    ) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("blade_node: {e}");
            return ExitCode::from(2);
        }
    };
    cfg.record_dir = record_dir;
    if let Some(path) = record {
        let with = cfg.parameters.with_values([
            ("record.path", &Value::String(path)),
            ("record.enabled", &Value::Bool(true)),
        ]);
        match with {
            Ok(p) => cfg.parameters = p,
            Err(e) => {
                eprintln!("blade_node: --record: {e}");
                return ExitCode::from(2);
            }
        }
    }
    if cfg.parameters.settings.record.enabled {
        let dir = cfg.next_bag_dir();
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
