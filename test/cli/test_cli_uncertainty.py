"""
``rot-convert`` by hand with ``--covariance`` and ``--angular-velocity``.

The worked case of docs/euler_uncertainty.md (pitch 30 degrees, a yaw body rate), the same
figures as the node's pipeline for the same Imu with frames, the near-lock case (the middle
angle only, never NaN), and the bad values: one line, exit status 2.
"""

import io
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert.cli import command as cli
from rot_convert.core.frames import frame_correction
from rot_convert.core.stream import StreamOptions
from rot_convert.pipeline import create_pipeline
from scipy.spatial.transform import Rotation
from support.euler_reference import world_jacobian
from support.whole_fields import typed_message

COVARIANCE = ('1e-4', '2e-5', '0', '2e-5', '1e-4', '0', '0', '0', '4e-4')


def run(*args: str) -> tuple:
    out, err = io.StringIO(), io.StringIO()
    status = cli.run(list(args), io.StringIO(), out, err)
    return status, out.getvalue(), err.getvalue()


def uncertainty(*args: str) -> dict:
    status, out, err = run('--json', *args)
    assert status == 0, err
    return json.loads(out)['euler_uncertainty']


def test_at_pitch_30_a_yaw_body_rate_gives_the_worked_euler_rates() -> None:
    got = uncertainty('--degrees', '--angular-velocity', '0', '0', '0.1', 'euler', '0', '30', '0')
    assert got['rates'] == pytest.approx([math.degrees(0.057735027), 0.0,
                                          math.degrees(0.115470054)], rel=1e-7)
    status, table, _ = run('--degrees', '--angular-velocity', '0', '0', '0.1', 'euler', '0',
                           '30', '0')
    assert status == 0 and 'euler rates [deg/s]' in table
    assert max(map(len, table.splitlines())) <= 100


def test_a_world_covariance_is_j_sigma_jt_about_the_fixed_axes() -> None:
    r = Rotation.from_euler('xyz', [20.0, -35.0, 110.0], degrees=True)
    got = uncertainty('--covariance', *COVARIANCE, 'quaternion', *map(str, r.as_quat()))
    sigma = np.array([float(v) for v in COVARIANCE]).reshape(3, 3)
    j = world_jacobian(r, 'xyz')
    want = j @ sigma @ j.T
    assert np.allclose(got['covariance'], want, rtol=1e-6, atol=1e-12)
    assert got['stddev'] == pytest.approx(np.sqrt(np.diag(want)), rel=1e-6)
    assert got['side'] == 'world' and 'withheld' not in got


def test_by_hand_is_the_nodes_pipeline_for_the_same_imu_with_frames() -> None:
    r_in = Rotation.from_euler('xyz', [10.0, 25.0, -60.0], degrees=True)
    frames = ('ned', 'frd', (5.0, 0.0, 30.0))
    values = (tuple(r_in.as_quat()) + tuple(float(v) for v in COVARIANCE)
              + (0.1, -0.2, 0.3) + (1e-3,) * 9 + (0.0, 0.0, -9.8) + (1e-2,) * 9)
    msg = typed_message('imu', values, 1, 2, 'imu_link')
    targets = {'euler_covariance': 'c', 'euler_stddev': 's', 'euler_rate': 'r',
               'singularity': 'x'}
    pipeline = create_pipeline('imu', targets, 'n', lambda d: d)
    chosen = SimpleNamespace(outputs=frozenset(targets) - {'singularity'},
                             stream=StreamOptions(frames=frame_correction(*frames)))
    from geometry_msgs.msg import Vector3Stamped
    from std_msgs.msg import Float64MultiArray
    out = dict(pipeline.process(serialize_message(msg), chosen, lambda: b''))
    node_cov = deserialize_message(out['c'], Float64MultiArray).data
    node_rates = deserialize_message(out['r'], Vector3Stamped).vector
    got = uncertainty('--input-world-frame', 'ned', '--input-body-frame', 'frd',
                      '--mounting-rpy-deg', '5', '0', '30', '--covariance-side', 'body',
                      '--covariance', *COVARIANCE, '--angular-velocity', '0.1', '-0.2', '0.3',
                      'quaternion', *(repr(float(v)) for v in r_in.as_quat()))
    assert np.allclose(np.ravel(got['covariance']), node_cov, rtol=1e-12, atol=1e-18)
    assert got['rates'] == pytest.approx([node_rates.x, node_rates.y, node_rates.z],
                                         rel=1e-12, abs=1e-15)


def test_near_gimbal_lock_only_the_middle_angle_is_given_never_nan() -> None:
    got = uncertainty('--covariance', *COVARIANCE, '--angular-velocity', '0', '0.2', '0',
                      'euler', '0', '1.5707963', '0')
    assert got['covariance'] is None and got['stddev'] is None and got['rates'] is None
    assert got['withheld']['reason'] == 'near_lock'
    assert got['middle_stddev'] == pytest.approx(math.sqrt(1e-4), rel=1e-6)
    assert got['middle_rate'] == pytest.approx(0.2, rel=1e-6)
    status, table, _ = run('--covariance', *COVARIANCE, 'euler', '0', '1.5707963', '0')
    assert status == 0 and 'near gimbal lock: middle angle only' in table
    assert 'nan' not in table.lower()


@pytest.mark.parametrize('args, words', [
    (('--covariance', '1', '2', 'euler', '0', '0', '0'), 'takes 9 numbers'),
    (('--covariance', *'123456789', 'euler', '0', '0', '0'), 'not symmetric'),
    (('--angular-velocity', 'nan', '0', '0', 'euler', '0', '0', '0'), 'finite'),
    (('--covariance-side', 'sideways', 'euler', '0', '0', '0'), 'world or body'),
    (('--angular-velocity', '0', '0', '1', '--stdin'), 'not --stdin'),
])
def test_bad_values_are_one_line_and_exit_2(args: tuple, words: str) -> None:
    status, out, err = run(*args)
    assert status == 2 and out == ''
    assert len(err.strip().splitlines()) == 1 and words in err, err
