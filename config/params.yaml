# Parameters of the rot_convert `converter` node, with their defaults.
# Installed to share/rot_convert/config/params.yaml; use with
#   ros2 run rot_convert converter --ros-args --params-file <this file>
# `/**:` applies to any node name; key by node name (e.g. `rot_convert:`) to target one.
/**:
  ros__parameters:
    # several inputs in one node (read-only; see multi_input.yaml): each name N subscribes to
    # the topic N, needs N.input_type and publishes under ~/N/
    # inputs: [front_imu, odom]
    # message type of the relative topic `input` (read-only): quaternion, imu, pose,
    # pose_with_covariance, odometry, transform, euler, axis_angle, matrix, pose_array,
    # magnetic_field (no orientation: its one output ~/magnetic_field is its default)
    input_type: quaternion
    # any of the 24 sequences: lower case extrinsic, upper case intrinsic; rpy = xyz
    euler_sequence: xyz
    angle_unit: rad                 # rad or deg, for ~/euler and euler input
    quaternion_sign: keep           # keep, positive_w, continuous
    unwrap_euler: false             # keep angles continuous instead of wrapping at +-pi
    outputs: [quaternion, euler, axis_angle]   # also: matrix; euler_covariance and
                                    # euler_stddev (imu, pose_with_covariance, odometry);
                                    # euler_rate (imu, odometry); the input's whole message,
                                    # every field in the output frames: imu, odometry, pose,
                                    # pose_with_covariance, transform, magnetic_field
    gimbal_warn_margin_deg: 1.0
    axis_angle_warn_margin_deg: 1.0
    norm_tolerance: 1.0e-6          # normalise and WARN above
    max_norm_error: 0.1             # reject above
    orthonormality_tolerance: 1.0e-6
    max_orthonormality_error: 0.1
    frame_id: ""                    # frame_id of the outputs for matrix input (no header)
    # frames of the input (read-only); every output is in ENU and the output body frame
    input_world_frame: enu          # enu, ned, nwu
    input_body_frame: flu           # flu, frd
    mounting_rpy_deg: [0.0, 0.0, 0.0]   # sensor frame relative to the output body frame
    output_frame_id: ""             # output body frame_id: Imu, MagneticField headers and
                                    # every child_frame_id; empty keeps the input's
    output_world_frame_id: ""       # output world frame_id: the headers of every other input
    input_qos: sensor_data          # best effort: receives from reliable and best effort
    output_qos: reliable            # serves reliable and best-effort subscribers
    input_qos_depth: 10
    output_qos_depth: 10
    diagnostics_period: 1.0         # seconds between /diagnostics messages
    executor: wait_set              # wait_set (own loop) or single (SingleThreadedExecutor), read-only
    autostart: true                 # configure and activate at start; false: lifecycle services
    # largest PoseArray converted (poses, read-only); larger ones are rejected as too_large
    max_batch_size: 100000
