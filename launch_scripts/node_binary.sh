#!/usr/bin/env bash
# node_binary.sh: prints the path of the blade_node binary that blade_node.sh and fleet.sh run.
#   BLADE_NODE=PATH       that binary (the tests: no cargo build under a running cargo);
#   in the source tree    cargo builds it (release), in CARGO_TARGET_DIR or target/;
#   installed by colcon   share/blade_dynamics/launch_scripts/ -> lib/blade_dynamics/blade_node.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
if [[ -n "${BLADE_NODE:-}" ]]; then
  echo "$BLADE_NODE"
elif [[ -f "$root/Cargo.toml" ]]; then
  cargo build --release --quiet --bin blade_node --manifest-path "$root/Cargo.toml" >&2
  echo "${CARGO_TARGET_DIR:-$root/target}/release/blade_node"
else
  echo "$root/../../lib/blade_dynamics/blade_node"
fi
