#!/usr/bin/env bash
# blade_sim_run.sh [ARGS...]: the paper's default case offline, from config/paper.yaml:
# the damped blade and its undamped baseline over 10 s (3 s spin-up, then 600 rad/s),
# written to out/paper/ (timeseries.csv, summary.json). Extra arguments go to `blade_sim run`:
#
#   launch_scripts/blade_sim_run.sh -p excitation.amplitude:=600 --out out/f600
set -euo pipefail
cd "$(dirname "$0")/.."
exec launch_scripts/blade_sim.sh run --params config/paper.yaml --out out/paper "$@"
