# ROS 2 build of blade_dynamics: the interfaces in msg/ (rosidl) and the Rust node blade_node
# (cargo). In a ROS 2 workspace with this repository under src/:
#
#   colcon build --packages-select blade_dynamics
#   source install/setup.bash
#   ros2 run blade_dynamics blade_node --ros-args -p real_time_factor:=0.1
#   ros2 launch blade_dynamics blade.launch.py namespace:=/disc/blade_00
#   python3 -c 'from blade_dynamics.msg import BladeState; print(BladeState.SLIP)'
#
# Messages only (no Rust toolchain needed), for a machine that only subscribes to the node:
#
#   colcon build --packages-select blade_dynamics --cmake-args -DBLADE_MESSAGES_ONLY=ON
#
# The node does not link against anything generated here: it serialises the same layouts itself
# (src/node/msg.rs; tests/messages.rs checks both against the ROS 2 IDL parser). The generated
# interfaces are for rclpy/rclcpp users and for `ros2 topic echo /state`.
cmake_minimum_required(VERSION 3.18)
project(blade_dynamics)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/BladeState.msg"
  "msg/BladeStateBatch.msg"
  "msg/BladedDiscState.msg"
  "msg/BladedDiscStateBatch.msg"
  "msg/DiscSpeedCommand.msg"
  "msg/ExcitationCommand.msg"
  "msg/SimulationEvent.msg"
  "msg/SimulationStats.msg"
  DEPENDENCIES builtin_interfaces std_msgs
)
ament_export_dependencies(rosidl_default_runtime)

option(BLADE_MESSAGES_ONLY "Build and install the interfaces only, not blade_node (no cargo needed)" OFF)
if(BLADE_MESSAGES_ONLY)
  message(STATUS "blade_dynamics: messages only (BLADE_MESSAGES_ONLY=ON); blade_node is not built")
  ament_package()
  return()
endif()

# blade_node, built by cargo. Cargo tracks its own sources, so the target runs every build and
# is a no-op when nothing changed. The default target directory is the source tree's target/,
# shared with `cargo build` and launch_scripts/blade_node.sh; set BLADE_CARGO_TARGET_DIR
# (e.g. to ${CMAKE_BINARY_DIR}/cargo) to keep the build out of the source tree.
find_program(CARGO_EXECUTABLE cargo REQUIRED)
set(BLADE_CARGO_TARGET_DIR "${CMAKE_CURRENT_SOURCE_DIR}/target"
  CACHE PATH "cargo --target-dir for blade_node")
set(BLADE_NODE_BINARY "${BLADE_CARGO_TARGET_DIR}/release/blade_node")
add_custom_target(blade_node_cargo ALL
  COMMAND "${CARGO_EXECUTABLE}" build --release --locked --bin blade_node
    --manifest-path "${CMAKE_CURRENT_SOURCE_DIR}/Cargo.toml"
    --target-dir "${BLADE_CARGO_TARGET_DIR}"
  BYPRODUCTS "${BLADE_NODE_BINARY}"
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  COMMENT "cargo build --release --bin blade_node"
  USES_TERMINAL
  VERBATIM
)

# `ros2 run blade_dynamics blade_node` looks in lib/<package>.
install(PROGRAMS "${BLADE_NODE_BINARY}" DESTINATION lib/${PROJECT_NAME})

install(DIRECTORY config DESTINATION share/${PROJECT_NAME})
# `ros2 launch blade_dynamics blade.launch.py` searches the whole share/<package> tree and
# refuses a file name found twice, so the launch file is installed once, into launch/, and left
# out of the copy of launch_scripts/.
install(FILES launch_scripts/blade.launch.py launch_scripts/fleet.launch.py
  DESTINATION share/${PROJECT_NAME}/launch)
install(DIRECTORY launch_scripts DESTINATION share/${PROJECT_NAME}
  USE_SOURCE_PERMISSIONS
  PATTERN "*.launch.py" EXCLUDE
)

ament_package()
