#!/usr/bin/env bash
# binary.sh NAME: prints the path of this package's binary NAME (blade_node or blade_sim), which
# blade_node.sh, fleet.sh and blade_sim.sh run:
#   BLADE_NODE=PATH / BLADE_SIM=PATH   that binary (the tests: no cargo build under a running cargo);
#   in the source tree    cargo builds it (release) in CARGO_TARGET_DIR or target/, saying so, with
#                         cargo's progress on stderr (up to date: a second);
#   installed by colcon   share/blade_dynamics/launch_scripts/ -> lib/blade_dynamics/NAME.
# A build after launch_scripts/run_tests.sh reuses the tests' build: the binaries are built with
# the same dependency features (Cargo.toml, serde's `alloc`; checked by tests/readme.rs).
set -euo pipefail
name="${1:?usage: binary.sh blade_node|blade_sim}"
case "$name" in
  blade_node) given="${BLADE_NODE:-}" ;;
  blade_sim) given="${BLADE_SIM:-}" ;;
  *) echo "binary.sh: unknown binary '$name': allowed are blade_node and blade_sim" >&2; exit 2 ;;
esac
root="$(cd "$(dirname "$0")/.." && pwd)"
if [[ -n "$given" ]]; then
  echo "$given"
elif [[ -f "$root/Cargo.toml" ]]; then
  target="${CARGO_TARGET_DIR:-$root/target}"
  echo "binary.sh: cargo build --release --bin $name (a second when up to date; a first build takes about 10 minutes on 2 cores)" >&2
  cargo build --release --bin "$name" --manifest-path "$root/Cargo.toml" >&2
  echo "$target/release/$name"
else
  installed="$root/../../lib/blade_dynamics/$name"
  if [[ ! -x "$installed" ]]; then
    echo "binary.sh: $name is not installed ($installed): colcon installs blade_node only; build blade_sim from the source tree (cargo build --release --bin blade_sim)" >&2
    exit 2
  fi
  echo "$installed"
fi
