"""Launch blade_node on the paper's configuration (config/paper.yaml of the installed package).

After `colcon build` and `source install/setup.bash` (CMakeLists.txt installs this file as
share/blade_dynamics/launch/blade.launch.py):

  ros2 launch blade_dynamics blade.launch.py
  ros2 launch blade_dynamics blade.launch.py real_time_factor:=0.1 namespace:=/disc/blade_00
  ros2 launch blade_dynamics blade.launch.py params_file:=/path/to/my.yaml
  ros2 launch blade_dynamics blade.launch.py --show-args

and in another terminal (with namespace:=/disc/blade_00 the names start with it):

  ros2 topic echo /state
  ros2 topic hz /joint_states
  ros2 param set /blade_node excitation.amplitude 500.0
  ros2 topic pub --once /disc_speed_cmd std_msgs/msg/Float64 "{data: 800.0}"

Without ROS 2 installed, launch_scripts/blade_node.sh starts the same node with the same file.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

PACKAGE = 'blade_dynamics'


def generate_launch_description():
    share = get_package_share_directory(PACKAGE)
    return LaunchDescription([
        DeclareLaunchArgument(
            'namespace', default_value='',
            description='Namespace of the node and its topics, e.g. /disc/blade_00'),
        DeclareLaunchArgument(
            'params_file', default_value=os.path.join(share, 'config', 'paper.yaml'),
            description='ROS 2 parameters file (default: the paper\'s configuration)'),
        DeclareLaunchArgument(
            'real_time_factor', default_value='1.0',
            description='Simulated seconds per wall second: 1.0 real time, 0.1 slow motion, '
                        '10.0 faster, 0.0 as fast as possible'),
        Node(
            package=PACKAGE,
            executable='blade_node',
            name='blade_node',
            namespace=LaunchConfiguration('namespace'),
            output='screen',
            emulate_tty=True,
            # Later entries win: the file first, then the launch argument on top of it.
            parameters=[
                LaunchConfiguration('params_file'),
                {'real_time_factor': ParameterValue(
                    LaunchConfiguration('real_time_factor'), value_type=float)},
            ],
        ),
    ])
