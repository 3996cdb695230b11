#!/usr/bin/env bash
# blade_sim.sh ARGS...: the offline tool, `blade_sim ARGS...`, built first if needed (binary.sh;
# BLADE_SIM=PATH gives the binary). Run from the project's root, as the README's commands are:
#
#   launch_scripts/blade_sim.sh params
#   launch_scripts/blade_sim.sh run --params config/paper.yaml --out out/paper
set -euo pipefail
sim="$("$(dirname "$0")/binary.sh" blade_sim)"
exec "$sim" "$@"
