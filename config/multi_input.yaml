# Several inputs in one `converter` node: one process for all of a robot's orientations.
# Installed to share/rot_convert/config/multi_input.yaml; use with
#   ros2 run rot_convert converter --ros-args --params-file <this file> \
#       -r front_imu:=/front/imu/data -r odom:=/odom -r objects:=/tracked/poses
# Each name N of `inputs` subscribes to the relative topic N (remap it as usual), takes the
# message type N.input_type (required) and publishes ~/N/quaternion, ~/N/euler, ... (a
# PoseArray: ~/N/quaternions, ~/N/euler_array, ~/N/axis_angle_array) and ~/N/singularity.
# /diagnostics carries one status `<node>: N conversion` per input (hardware_id: the input
# topic) and the node-wide `<node>: summary`.
# Every conversion parameter has a per-input N.<parameter>; one left out takes the node-wide
# value below. output_qos, output_qos_depth, diagnostics_period and executor are node-wide.
# `/**:` applies to any node name (also with -r __node:=imu_conv or a namespace); to target
# one node of several, key by its name instead (`imu_conv:`, or `/robot1/imu_conv:`).
/**:
  ros__parameters:
    inputs: [front_imu, odom, objects]
    # node-wide values: the default of every input's own parameter
    euler_sequence: rpy
    angle_unit: deg
    outputs: [quaternion, euler, axis_angle]
    diagnostics_period: 1.0
    front_imu:
      # an IMU whose driver reports NED / FRD (many autopilots); converted to ENU / FLU
      input_type: imu
      input_world_frame: ned
      input_body_frame: frd
      mounting_rpy_deg: [0.0, 0.0, 0.0]
      output_frame_id: base_link
      outputs: [quaternion, euler, imu]     # ~/front_imu/imu: the whole Imu in ENU / FLU
      input_qos: sensor_data
      input_qos_depth: 50
    odom:
      input_type: odometry
      unwrap_euler: true                     # continuous yaw for plots
      quaternion_sign: continuous
      input_qos: reliable
    objects:
      # tracked objects: every orientation of a PoseArray in one batch call
      input_type: pose_array
      euler_sequence: ZYX
      max_batch_size: 1000
