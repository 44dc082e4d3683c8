#!/usr/bin/env python3
"""
Time one message through the node's pipeline with frame settings against the default.

Not a test: it prints a Markdown table. Each row is one serialized message through
:meth:`rot_convert.pipeline.single.SinglePipeline.process` (or the PoseArray pipeline), bytes
in, every output's bytes out, as the node's ``on_raw`` and ``rot-convert bag`` run it:

* a QuaternionStamped to the three default outputs: default settings, then NED/FRD input
  mounted at (0, 0, 90) degrees, then the same with ``output_frame_id``;
* an Imu to the three default outputs, default and NED/FRD; then with ``~/imu`` too, for a
  quarter-turn mounting (covariances reordered) and for (5, 0, 30) degrees (A S A^T);
* an Imu to the default outputs and ``euler_covariance``, ``euler_stddev`` and
  ``euler_rate``, default frames and NED/FRD at (5, 0, 30) degrees;
* a PoseArray of 100 poses, default and NED/FRD, and one of 4 poses, default.

The rows take turns pass by pass (a pass is ``--number`` calls) and each row's figure is its
best pass, so that load from other work slows every row alike.

Usage, from the repository root: ``.venv/bin/python bench/bench_pipeline_frames.py``.
``--default-only`` times the default rows alone; with ``ROT_CONVERT_ROOT`` naming another
source tree (e.g. an export of an older commit) that tree's pipeline is timed, for the
before/after check of the default path.
"""

import argparse
import os
import sys
import time
from types import SimpleNamespace
from typing import Any, Callable, Dict, List, Optional

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.environ.get('ROT_CONVERT_ROOT') or os.path.dirname(HERE))

import common  # noqa: E402

from geometry_msgs.msg import Pose  # noqa: E402
from geometry_msgs.msg import PoseArray  # noqa: E402
from geometry_msgs.msg import QuaternionStamped  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from rot_convert.core.stream import StreamOptions  # noqa: E402
from rot_convert.pipeline.pose_array import ArrayPipeline  # noqa: E402
from rot_convert.pipeline.single import SinglePipeline  # noqa: E402

#: A generic orientation, away from every singularity of the default sequence (x, y, z, w).
Q = (0.1825741858350554, 0.3651483716701107, 0.5477225575051661, 0.7302967433402214)
DEFAULT_OUTPUTS = ('quaternion', 'euler', 'axis_angle')
UNCERTAINTY = ('euler_covariance', 'euler_stddev', 'euler_rate')
TARGETS = ('quaternion', 'euler', 'axis_angle', 'matrix') + UNCERTAINTY + (
    'imu', 'odometry', 'singularity')


def settings(frames: Any = None, outputs: tuple = DEFAULT_OUTPUTS) -> Any:
    """Return what the pipeline reads of the settings."""
    if frames is None:
        return SimpleNamespace(stream=StreamOptions(), outputs=frozenset(outputs))
    from rot_convert.core.frames import frame_correction
    stream = StreamOptions(frames=frame_correction(*frames))
    return SimpleNamespace(stream=stream, outputs=frozenset(outputs))


def single(input_type: str, output_world_frame_id: str = '') -> SinglePipeline:
    extra = {'output_world_frame_id': output_world_frame_id} if output_world_frame_id else {}
    return SinglePipeline(input_type, {name: name for name in TARGETS}, 'bench: singularity',
                          lambda data: data, **extra)


def messages() -> Dict[str, bytes]:
    """Return the serialized inputs."""
    q = QuaternionStamped()
    q.header.frame_id = 'imu_link'
    q.quaternion.x, q.quaternion.y, q.quaternion.z, q.quaternion.w = Q
    imu = common.imu_message(Q)
    array = PoseArray()
    array.header.frame_id = 'map'
    for _ in range(100):
        pose = Pose()
        p = pose.orientation
        p.x, p.y, p.z, p.w = Q
        array.poses.append(pose)
    small = PoseArray(header=array.header, poses=array.poses[:4])
    return {'quaternion': serialize_message(q), 'imu': serialize_message(imu),
            'odometry': serialize_message(common.odometry_message(Q)),
            'pose_array': serialize_message(array), 'pose_array_4': serialize_message(small)}


def cases(default_only: bool = False) -> Dict[str, Callable[[], object]]:
    """Return the rows: label -> one message through its pipeline."""
    data = messages()
    ned = ('ned', 'frd', (0.0, 0.0, 90.0))
    general = ('ned', 'frd', (5.0, 0.0, 30.0))
    with_imu = DEFAULT_OUTPUTS + ('imu',)
    rows: Dict[str, Callable[[], object]] = {}

    def row(label: str, pipeline: Any, message: bytes, chosen: Any) -> None:
        def call() -> object:
            return pipeline.process(message, chosen, lambda: b'')
        assert call(), label
        rows[label] = call

    arrays = {'quaternions': 'q', 'euler_array': 'e', 'axis_angle_array': 'a',
              'singularity': 's'}
    row('QuaternionStamped, default', single('quaternion'), data['quaternion'], settings())
    row('Imu, default', single('imu'), data['imu'], settings())
    row('PoseArray of 100, default', ArrayPipeline(arrays, 'bench', lambda d: d),
        data['pose_array'], settings())
    row('PoseArray of 4, default', ArrayPipeline(arrays, 'bench', lambda d: d),
        data['pose_array_4'], settings())
    if default_only:
        return rows
    row('QuaternionStamped, NED/FRD, mounting 0 0 90', single('quaternion'),
        data['quaternion'], settings(ned))
    row('QuaternionStamped, NED/FRD, mounting 0 0 90, output_world_frame_id',
        single('quaternion', 'odom'), data['quaternion'], settings(ned))
    row('Imu, NED/FRD, mounting 0 0 90', single('imu'), data['imu'], settings(ned))
    row('Imu + ~/imu, NED/FRD, mounting 0 0 90', single('imu'), data['imu'],
        settings(ned, with_imu))
    row('Imu + ~/imu, NED/FRD, mounting 5 0 30', single('imu'), data['imu'],
        settings(general, with_imu))
    row('Imu + the Euler covariance, stddev and rate', single('imu'), data['imu'],
        settings(None, DEFAULT_OUTPUTS + UNCERTAINTY))
    row('Imu + the Euler covariance, stddev and rate, NED/FRD, mounting 5 0 30',
        single('imu'), data['imu'], settings(general, DEFAULT_OUTPUTS + UNCERTAINTY))
    row('Odometry, default', single('odometry'), data['odometry'], settings())
    row('Odometry, default, NED/FRD, mounting 5 0 30', single('odometry'), data['odometry'],
        settings(general))
    row('Odometry + ~/odometry, NED/FRD, mounting 5 0 30', single('odometry'),
        data['odometry'], settings(general, DEFAULT_OUTPUTS + ('odometry',)))
    row('Odometry, ~/quaternion only, NED/FRD, mounting 5 0 30', single('odometry'),
        data['odometry'], settings(general, ('quaternion',)))
    row('Odometry, ~/odometry only, NED/FRD, mounting 5 0 30', single('odometry'),
        data['odometry'], settings(general, ('odometry',)))
    row('PoseArray of 100, NED/FRD, mounting 0 0 90',
        ArrayPipeline(arrays, 'bench', lambda d: d), data['pose_array'], settings(ned))
    return rows


def main(argv: Optional[List[str]] = None) -> int:
    """Time every row, taking turns, and print a Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--number', type=int, default=2000)
    parser.add_argument('--passes', type=int, default=30)
    parser.add_argument('--default-only', action='store_true')
    args = parser.parse_args(argv)
    rows = cases(args.default_only)
    best = dict.fromkeys(rows, float('inf'))
    for _ in range(args.passes):
        for label, call in rows.items():
            number = args.number // 20 if label.startswith('PoseArray') else args.number
            start = time.perf_counter()
            for _ in range(number):
                call()
            best[label] = min(best[label], (time.perf_counter() - start) / number * 1e6)
    print('load average %s; best of %d passes, the rows taking turns' % (
        ' '.join('%.2f' % v for v in os.getloadavg()), args.passes))
    print()
    print('| one message through the pipeline | us per message |')
    print('|---|---:|')
    for label, us in best.items():
        print('| %s | %.2f |' % (label, us))
    return 0


if __name__ == '__main__':
    sys.exit(main())
