"""Launch a fleet of mistuned blades on one bladed disc: N blade_node processes, each in its own
namespace /disc/blade_00, /disc/blade_01, ..., each blade's stiffness, contact stiffness and
friction coefficient scattered from one seed (parameters mistuning.*), all listening to one
disc speed command topic, /disc/disc_speed_cmd (and /disc/disc_speed_command).

After `colcon build` and `source install/setup.bash`:

  ros2 launch blade_dynamics fleet.launch.py blades:=24 seed:=7 scatter:=0.02
  ros2 topic pub --once /disc/disc_speed_cmd std_msgs/msg/Float64 "{data: 800.0}"
  ros2 topic echo /disc/blade_03/state

DDS is the distributed engine: to spread the disc over several machines on one ROS_DOMAIN_ID,
run the same launch on each with its share of the blades, e.g. on two machines

  machine A: ros2 launch blade_dynamics fleet.launch.py blades:=48 first:=0 count:=24
  machine B: ros2 launch blade_dynamics fleet.launch.py blades:=48 first:=24 count:=24

Blade i gets the same properties wherever it runs (the scatter depends only on seed and i).
Only blade 0 publishes /clock. Without ROS 2 installed, launch_scripts/fleet.sh does the same.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = 'blade_dynamics'
DISC_NAMESPACE = '/disc'


def blade_nodes(context):
    """One Node action per blade of this machine's share."""
    value = lambda name: LaunchConfiguration(name).perform(context)
    blades, first = int(value('blades')), int(value('first'))
    count = int(value('count')) if value('count') else blades - first
    if blades < 1 or not 0 <= first < blades or count < 1 or first + count > blades:
        raise RuntimeError(
            f'fleet.launch.py: blades:={blades} first:={first} count:={count}: '
            'allowed is blades >= 1, 0 <= first < blades, 1 <= count <= blades - first')
    nodes = []
    for i in range(first, first + count):
        nodes.append(Node(
            package=PACKAGE,
            executable='blade_node',
            name='blade_node',
            namespace=f'{DISC_NAMESPACE}/blade_{i:02d}',
            output='screen',
            parameters=[
                value('params_file'),
                {
                    'mistuning.scatter': float(value('scatter')),
                    'mistuning.seed': int(value('seed')),
                    'mistuning.blade': i,
                    'publish_rate': float(value('publish_rate')),
                    'real_time_factor': float(value('real_time_factor')),
                    'publish_clock': i == 0,
                },
            ],
            remappings=[
                ('disc_speed_cmd', f'{DISC_NAMESPACE}/disc_speed_cmd'),
                ('disc_speed_command', f'{DISC_NAMESPACE}/disc_speed_command'),
            ],
        ))
    return nodes


def generate_launch_description():
    share = get_package_share_directory(PACKAGE)
    return LaunchDescription([
        DeclareLaunchArgument('blades', default_value='8',
                              description='Blades on the disc (all machines together)'),
        DeclareLaunchArgument('first', default_value='0',
                              description='Index of the first blade this launch starts'),
        DeclareLaunchArgument('count', default_value='',
                              description='Blades this launch starts (default: first to the last)'),
        DeclareLaunchArgument('seed', default_value='0',
                              description='Seed of the mistuning scatter'),
        DeclareLaunchArgument('scatter', default_value='0.02',
                              description='Relative standard deviation of k1, kd and mu (0 to 0.1)'),
        DeclareLaunchArgument('params_file',
                              default_value=os.path.join(share, 'config', 'paper.yaml'),
                              description='ROS 2 parameters file shared by every blade'),
        DeclareLaunchArgument('publish_rate', default_value='100.0',
                              description='Rate of state, joint_states and contact_wrench (Hz)'),
        DeclareLaunchArgument('real_time_factor', default_value='1.0',
                              description='Simulated seconds per wall second (0: as fast as possible)'),
        OpaqueFunction(function=blade_nodes),
    ])
