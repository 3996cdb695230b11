#!/usr/bin/env bash
# fleet.sh BLADES [--seed S] [--scatter X] [--first K] [--count C] [-- ROS ARGS...]:
# a bladed disc of BLADES mistuned blades without a ROS 2 installation, as fleet.launch.py
# starts it: one blade_node per blade in namespace /disc/blade_NN, the blade's properties
# scattered from the seed (mistuning.*), all on one disc speed command topic
# /disc/disc_speed_cmd; only blade 0 publishes /clock. The ROS ARGS after -- go to every node
# (after the paper's configuration file, so they win over it).
#
#   launch_scripts/netns.sh launch_scripts/fleet.sh 8 --seed 7 --scatter 0.02
#   launch_scripts/netns.sh launch_scripts/fleet.sh 16 -- -p publish_rate:=1000.0
#
# Across machines on one ROS_DOMAIN_ID: each runs its share with --first and --count (blade i
# is the same blade on any machine). Ctrl-C or SIGTERM stops every node (each finishes its
# recording, if any); the exit status is 0 if all of them exited 0. BLADE_NODE=PATH runs that
# binary instead of building one.
set -euo pipefail
usage() { echo "usage: fleet.sh BLADES [--seed S] [--scatter X] [--first K] [--count C] [-- ROS ARGS...]" >&2; exit 2; }
[[ $# -ge 1 && "$1" =~ ^[0-9]+$ && "$1" -ge 1 ]] || usage
blades=$1; shift
seed=0 scatter=0.02 first=0 count=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seed) seed=${2:?}; shift 2 ;;
    --scatter) scatter=${2:?}; shift 2 ;;
    --first) first=${2:?}; shift 2 ;;
    --count) count=${2:?}; shift 2 ;;
    --) shift; break ;;
    *) usage ;;
  esac
done
[[ -n "$count" ]] || count=$((blades - first))
if (( first < 0 || first >= blades || count < 1 || first + count > blades )); then
  echo "fleet.sh: --first $first --count $count with $blades blades: allowed is 0 <= first < blades, 1 <= count <= blades - first" >&2
  exit 2
fi
root="$(cd "$(dirname "$0")/.." && pwd)"
node="$("$root/launch_scripts/node_binary.sh")"
pids=()
signalled=0
stop() { signalled=1; kill -TERM "${pids[@]}" 2>/dev/null || true; }
trap stop INT TERM
for ((i = first; i < first + count && !signalled; i++)); do
  ns=$(printf '/disc/blade_%02d' "$i")
  clock=false; [[ $i -eq 0 ]] && clock=true
  "$node" --ros-args --params-file "$root/config/paper.yaml" \
    -r __ns:="$ns" -r disc_speed_cmd:=/disc/disc_speed_cmd -r disc_speed_command:=/disc/disc_speed_command \
    -p mistuning.scatter:="$scatter" -p mistuning.seed:="$seed" -p mistuning.blade:="$i" \
    -p publish_clock:=$clock "$@" &
  pids+=($!)
done
echo "fleet.sh: $count blades (${first} to $((first + count - 1)) of $blades), seed $seed, scatter $scatter" >&2
rc=0
for p in "${pids[@]}"; do
  status=0
  wait "$p" || status=$?
  # A trapped signal interrupts wait (status > 128): wait again for the node's own status.
  if (( signalled && status > 128 )); then
    status=0
    wait "$p" || status=$?
  fi
  [[ $status -eq 0 ]] || rc=$status
done
exit $rc
