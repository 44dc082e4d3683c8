#!/usr/bin/env python3
"""
Write a rosbag2 bag of a tumbling body for ``rot-convert bag`` (the README's example, the bench).

Usage::

    python bench/make_bag.py OUTPUT [--count N] [--storage mcap|sqlite3] [--imu-only] [--force]

The body turns about a slowly precessing axis so that, within every 2000 messages at 100 Hz,
its pitch passes +-90 degrees (gimbal lock of xyz) and its rotation angle passes pi. Topics:

* ``/imu`` (sensor_msgs/msg/Imu, N messages): the orientation, with one message in 500 with
  NaN in it, one in 1000 exactly at gimbal lock and one in 700 flagged "no orientation"
  (``orientation_covariance[0] = -1``);
* unless ``--imu-only``: ``/pose`` (geometry_msgs/msg/PoseStamped, N / 10), ``/tf``
  (tf2_msgs/msg/TFMessage, N / 10, frames ``base_link`` and ``camera``), ``/rpy``
  (geometry_msgs/msg/Vector3Stamped Euler angles in radians, N / 10), ``/markers``
  (geometry_msgs/msg/PoseArray of 4 poses, N / 100) and ``/chatter`` (std_msgs/msg/String,
  not converted).

Messages are serialized with rosbags; nothing here needs ROS.
"""

import argparse
import math
from pathlib import Path
import shutil
import sys
from typing import Any, Dict, Tuple

import numpy as np
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer
from rosbags.typesys import get_typestore
from rosbags.typesys import Stores

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
T = TYPESTORE.types
START_NS = 1_700_000_000 * 10 ** 9
PERIOD_NS = 10_000_000      # 100 Hz


def orientation(k: int) -> Tuple[float, float, float, float]:
    """Return the body's quaternion (x, y, z, w) at message ``k``."""
    s = 2.0 * math.pi * k / 2000.0
    # Pitch sweeps through +-90 deg; roll and yaw drift; the angle passes pi.
    roll, pitch, yaw = 0.6 * math.sin(0.5 * s), 1.62 * math.sin(s), 2.9 * math.sin(0.25 * s)
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    # xyz extrinsic (REP 103 roll, pitch, yaw): q = qz(yaw) qy(pitch) qx(roll)
    w = cy * cp * cr + sy * sp * sr
    x = cy * cp * sr - sy * sp * cr
    y = cy * sp * cr + sy * cp * sr
    z = sy * cp * cr - cy * sp * sr
    return x, y, z, w


def header(k: int, frame_id: str) -> Any:
    """Return the header of message ``k``."""
    sec, nanosec = divmod(START_NS + k * PERIOD_NS, 10 ** 9)
    return T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id=frame_id)


def quaternion(x: float, y: float, z: float, w: float) -> Any:
    """Return a geometry_msgs/msg/Quaternion."""
    return T['geometry_msgs/msg/Quaternion'](x=x, y=y, z=z, w=w)


def vector3(x: float, y: float, z: float) -> Any:
    """Return a geometry_msgs/msg/Vector3."""
    return T['geometry_msgs/msg/Vector3'](x=x, y=y, z=z)


def imu(k: int) -> Any:
    """Return Imu message ``k``."""
    x, y, z, w = orientation(k)
    covariance = np.zeros(9)
    if k % 500 == 250:
        x = math.nan
    if k % 1000 == 600:                 # exactly at gimbal lock: pitch = 90 deg
        x, y, z, w = 0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)
    if k % 700 == 350:
        covariance[0] = -1.0
    return T['sensor_msgs/msg/Imu'](
        header=header(k, 'imu_link'), orientation=quaternion(x, y, z, w),
        orientation_covariance=covariance, angular_velocity=vector3(0.0, 0.0, 0.0),
        angular_velocity_covariance=np.zeros(9), linear_acceleration=vector3(0.0, 0.0, 9.81),
        linear_acceleration_covariance=np.zeros(9))


def pose(k: int) -> Any:
    """Return a geometry_msgs/msg/Pose of the body at message ``k``."""
    return T['geometry_msgs/msg/Pose'](
        position=T['geometry_msgs/msg/Point'](x=0.01 * k, y=0.0, z=1.0),
        orientation=quaternion(*orientation(k)))


def transform(k: int, parent: str, child: str, q: Tuple[float, float, float, float]) -> Any:
    """Return a geometry_msgs/msg/TransformStamped."""
    return T['geometry_msgs/msg/TransformStamped'](
        header=header(k, parent), child_frame_id=child,
        transform=T['geometry_msgs/msg/Transform'](
            translation=vector3(0.1, 0.0, 0.2), rotation=quaternion(*q)))


def write_bag(path: Path, count: int, storage: str, imu_only: bool) -> Dict[str, int]:
    """Write the bag; return the number of messages written on each topic."""
    writer = Writer(path, version=8, storage_plugin={
        'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[storage])
    writer.open()
    serialize = TYPESTORE.serialize_cdr

    written: Dict[str, int] = {}

    def connection(topic: str, msgtype: str) -> Tuple[Any, str]:
        written[topic] = 0
        return writer.add_connection(topic, msgtype, typestore=TYPESTORE), msgtype

    imu_c = connection('/imu', 'sensor_msgs/msg/Imu')
    if not imu_only:
        pose_c = connection('/pose', 'geometry_msgs/msg/PoseStamped')
        tf_c = connection('/tf', 'tf2_msgs/msg/TFMessage')
        rpy_c = connection('/rpy', 'geometry_msgs/msg/Vector3Stamped')
        markers_c = connection('/markers', 'geometry_msgs/msg/PoseArray')
        chatter_c = connection('/chatter', 'std_msgs/msg/String')

    def put(c: Tuple[Any, str], k: int, message: Any) -> None:
        writer.write(c[0], START_NS + k * PERIOD_NS, serialize(message, c[1]))
        written[c[0].topic] += 1

    for k in range(count):
        put(imu_c, k, imu(k))
        if imu_only or k % 10:
            continue
        put(pose_c, k, T['geometry_msgs/msg/PoseStamped'](header=header(k, 'map'),
                                                          pose=pose(k)))
        camera = (0.5, -0.5, 0.5, -0.5)
        put(tf_c, k, T['tf2_msgs/msg/TFMessage'](transforms=[
            transform(k, 'odom', 'base_link', orientation(k)),
            transform(k, 'base_link', 'camera', camera)]))
        x, y, z, w = orientation(k)
        roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
        pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
        yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        put(rpy_c, k, T['geometry_msgs/msg/Vector3Stamped'](
            header=header(k, 'imu_link'), vector=vector3(roll, pitch, yaw)))
        if k % 100 == 0:
            poses = [pose(k + 37 * i) for i in range(4)]
            if k % 1000 == 500:
                poses[2].orientation = quaternion(0.0, 0.0, 0.0, 0.0)
            put(markers_c, k, T['geometry_msgs/msg/PoseArray'](
                header=header(k, 'map'), poses=poses))
            put(chatter_c, k, T['std_msgs/msg/String'](data=f'message {k}'))
    writer.close()
    return written


def main() -> int:
    """Parse the arguments and write the bag."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('output', type=Path, help='the bag directory to create')
    parser.add_argument('--count', type=int, default=3000, help='Imu messages (default 3000)')
    parser.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    parser.add_argument('--imu-only', action='store_true', help='write /imu only')
    parser.add_argument('--force', action='store_true', help='replace an existing OUTPUT')
    args = parser.parse_args()
    if args.output.exists():
        if not args.force:
            print(f'make_bag.py: error: {args.output} exists already (use --force)',
                  file=sys.stderr)
            return 2
        shutil.rmtree(args.output)
    written = write_bag(args.output, args.count, args.storage, args.imu_only)
    topics = ', '.join(f'{topic} {n}' for topic, n in written.items())
    noun = 'topic' if len(written) == 1 else 'topics'
    print(f'{args.output}: {sum(written.values())} messages on {len(written)} {noun} '
          f'({args.storage}): {topics}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
