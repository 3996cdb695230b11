# ros_env.sh: to be sourced (bash), after launch_scripts/setup_ros.sh. Puts the project's venv
# (ROS 2 Kilted rclpy on rmw_fastrtps_cpp, the Cyclone DDS peer, the bag readers) first on PATH
# and overlays the colcon workspace with our messages, so that `python3` is that interpreter and
# `from blade_dynamics.msg import BladeState` works:
#
#   . launch_scripts/ros_env.sh && python3 examples/listener.py
_blade_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
_blade_venv=${BLADE_VENV:-$_blade_root/target/ros-venv}
_blade_ws=${BLADE_ROS_WS:-$_blade_root/target/ros_ws}
if [[ ! -x $_blade_venv/bin/python || ! -f $_blade_ws/install/local_setup.sh ]]; then
  echo "ros_env.sh: run launch_scripts/setup_ros.sh first" >&2
  return 2 2>/dev/null || exit 2
fi
export VIRTUAL_ENV=$_blade_venv
export PATH=$_blade_venv/bin:$PATH
export AMENT_PREFIX_PATH=$_blade_venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}
export RMW_IMPLEMENTATION=${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}
# colcon's script reads unset variables: not under `set -u` (run_tests.sh has it on).
case $- in *u*) _blade_nounset=1; set +u ;; *) _blade_nounset= ;; esac
# shellcheck disable=SC1091
COLCON_CURRENT_PREFIX=$_blade_ws/install . "$_blade_ws/install/local_setup.sh"
[[ -n $_blade_nounset ]] && set -u
unset _blade_nounset
unset _blade_root _blade_venv _blade_ws
