#!/usr/bin/env bash
# blade_node.sh [ROS ARGS...]: the ROS 2 node blade_node on the paper's configuration, without a
# ROS 2 installation. Builds the node with cargo if needed, then runs
#
#   target/release/blade_node --ros-args --params-file config/paper.yaml [ROS ARGS...]
#
# The extra arguments are ROS 2 arguments; they come after the file, so they win over it:
#
#   launch_scripts/blade_node.sh
#   launch_scripts/blade_node.sh -p real_time_factor:=0.1 -r __ns:=/disc/blade_00
#   launch_scripts/blade_node.sh --record out/run1     # and record it all to a rosbag2 (MCAP)
#   launch_scripts/blade_node.sh --record-dir /data --record run1   # recordings confined to /data
#   ROS_DOMAIN_ID=7 launch_scripts/blade_node.sh -p excitation.amplitude:=600.0
#   ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE=$PWD/keys \
#     launch_scripts/blade_node.sh --enclave /blade_dynamics/blade_node   # SROS2 (keystore.sh)
#
# Then, in another terminal with ROS 2 (same network, same ROS_DOMAIN_ID; with the namespace
# above, every name starts with /disc/blade_00):
#
#   ros2 topic echo /state
#   ros2 topic hz /joint_states
#   ros2 param set /blade_node excitation.amplitude 500.0
#   ros2 topic pub --once /disc_speed_cmd std_msgs/msg/Float64 "{data: 800.0}"
#
# On a machine whose only allowed network is loopback, start it inside the private loopback
# namespace, and run every peer under that same call (see netns.sh):
#
#   launch_scripts/netns.sh launch_scripts/blade_node.sh
#   launch_scripts/netns.sh bash -c 'launch_scripts/blade_node.sh & sleep 2; ros2 topic echo /state'
#
# Ctrl-C stops the node (exit status 0). A copy installed by colcon
# (share/blade_dynamics/launch_scripts/) runs the installed lib/blade_dynamics/blade_node.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
node="$("$root/launch_scripts/node_binary.sh")"
# Options of the node itself (--record-dir DIR, --record BAG) come before the ROS arguments.
pre=()
while [[ $# -gt 0 && ( "$1" == --record || "$1" == --record=* || "$1" == --record-dir || "$1" == --record-dir=* ) ]]; do
  if [[ "$1" == --record || "$1" == --record-dir ]]; then pre+=("$1" "${2:?$1 needs a directory}"); shift 2
  else pre+=("$1"); shift; fi
done
exec "$node" "${pre[@]}" --ros-args --params-file "$root/config/paper.yaml" "$@"
