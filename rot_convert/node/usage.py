"""
The ``converter --help`` text, built from the parameter table so that it cannot drift.

Printed by ``converter --help`` (or ``-h``) before rclpy starts, so it needs no DDS.
"""

from rot_convert.node.parameters import help_rows
from rot_convert.node.params import PARAMETERS


def usage() -> str:
    """Return the ``converter --help`` text: what it does, topics, parameters, an example."""
    lines = [
        'usage: converter [-h] [--ros-args [-p NAME:=VALUE]... [--params-file FILE]',
        '                 [-r input:=TOPIC] [-r __node:=NAME] [-r __ns:=NAMESPACE]]',
        '',
        'Subscribe to orientations on the topic `input` and republish them as a unit',
        'quaternion, Euler angles and a rotation vector, with diagnostics near singularities.',
        '',
        'topics (with the default node name rot_convert):',
        '  input                   subscribed; its type is chosen by input_type',
        '  ~/quaternion            geometry_msgs/msg/QuaternionStamped',
        '  ~/euler                 geometry_msgs/msg/Vector3Stamped (angles of euler_sequence)',
        '  ~/axis_angle            geometry_msgs/msg/Vector3Stamped (rotation vector, rad)',
        '  ~/matrix                std_msgs/msg/Float64MultiArray (when outputs has matrix)',
        '  ~/euler_covariance      std_msgs/msg/Float64MultiArray, 3x3 (imu, odometry,',
        '                          pose_with_covariance input)',
        '  ~/euler_stddev, ~/euler_rate   geometry_msgs/msg/Vector3Stamped (the same; rates:',
        '                          imu, odometry)',
        "                          the Euler angles' sigma and rates, when outputs has them",
        '  ~/imu, ~/odometry, ~/pose, ~/pose_with_covariance, ~/transform, ~/magnetic_field',
        '                          the input whole in ENU and the output body frame, each',
        '                          for its own input_type, when outputs has it',
        '  ~/quaternions, ~/euler_array, ~/axis_angle_array   for input_type pose_array',
        '  ~/singularity           diagnostic_msgs/msg/DiagnosticArray, inputs not OK',
        '  /diagnostics            the status <node>: conversion with counts',
        '',
        'several inputs (inputs: [N, ...]): input N subscribes to the topic N (type',
        'N.input_type, required), publishes ~/N/quaternion and the rest, reports',
        '<node>: N conversion and <node>: summary; N.<parameter> overrides each parameter',
        'but inputs, output_qos, output_qos_depth, diagnostics_period, executor and',
        'autostart.',
        '',
        'managed (autostart:=false): starts unconfigured; ~/change_state, ~/get_state and the',
        'other lifecycle services drive it (ros2 lifecycle set <node> configure, or the',
        "package's lifecycle command: lifecycle set <node> configure).",
        '',
        'parameters (default):',
    ]
    lines += help_rows(PARAMETERS) + [
        '',
        'Parameter sources apply in command-line order: the later one wins.',
        '',
        'example:',
        '  converter --ros-args --params-file install/rot_convert/share/rot_convert/config/'
        'params.yaml \\',
        '      -p input_type:=imu -r input:=/imu/data',
        '  converter --ros-args --params-file install/rot_convert/share/rot_convert/config/'
        'multi_input.yaml \\',
        '      -r front_imu:=/front/imu/data -r odom:=/odom -r objects:=/tracked/poses',
    ]
    return '\n'.join(lines)
