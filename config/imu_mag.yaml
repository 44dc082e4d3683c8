# An IMU and its magnetometer in one `converter` node, both in the driver's NED / FRD axes
# (many autopilots), republished whole in ENU / FLU as base_link.
# Installed to share/rot_convert/config/imu_mag.yaml; use with
#   ros2 run rot_convert converter --ros-args --params-file <this file> \
#       -r imu:=/fmu/imu -r mag:=/fmu/mag
# ~/imu/imu is the whole Imu (orientation, rates, acceleration and their covariances) and
# ~/mag/magnetic_field the whole MagneticField (field and covariance), each in the output
# body frame: the same frame parameters for both, so the two stay consistent.
# `/**:` applies to any node name; key by node name (e.g. `rot_convert:`) to target one.
/**:
  ros__parameters:
    inputs: [imu, mag]
    # node-wide values: the default of every input's own parameter
    input_world_frame: ned
    input_body_frame: frd
    mounting_rpy_deg: [0.0, 0.0, 0.0]
    output_frame_id: base_link
    angle_unit: deg
    imu:
      input_type: imu
      outputs: [euler, imu]
    mag:
      input_type: magnetic_field
      outputs: [magnetic_field]
