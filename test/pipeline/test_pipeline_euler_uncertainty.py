"""
The Euler uncertainty outputs of an Imu, through the pipeline: against scipy's angles.

The reference is independent of :mod:`rot_convert.core.euler_uncertainty`: the Jacobian of
scipy's ``as_euler`` by central differences of the output orientation turned about its own
(body) axes, ``R exp([h e_k]x)``, and the rates by differences of the angles of
``R exp([+-omega dt]x)`` (:mod:`support.euler_reference`). The covariance is the Imu's,
rotated into the output body frame as scipy rotates it (``A S A^T``).
"""

import math
from types import SimpleNamespace
from typing import Any, List, Sequence

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert.core.frames import frame_correction
from rot_convert.core.stream import StreamOptions
from rot_convert.pipeline.single import SinglePipeline
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu
from support.euler_reference import body_jacobian
from support.euler_reference import body_rates
from support.typed import _msg_type_of
from test_pipeline_frames import vector_matrix
from test_pipeline_frames import world_matrix

UNCERTAINTY = ('euler_covariance', 'euler_stddev', 'euler_rate')
TYPES = {'euler': 'geometry_msgs/msg/Vector3Stamped',
         'euler_covariance': 'std_msgs/msg/Float64MultiArray',
         'euler_stddev': 'geometry_msgs/msg/Vector3Stamped',
         'euler_rate': 'geometry_msgs/msg/Vector3Stamped', 'imu': 'sensor_msgs/msg/Imu',
         'singularity': 'diagnostic_msgs/msg/DiagnosticArray'}


def settings(outputs: Sequence[str] = ('euler',) + UNCERTAINTY, world: str = 'enu',
             body: str = 'flu', **stream: Any) -> Any:
    """Return what the pipeline reads of the settings."""
    correction = frame_correction(world, body, (0.0, 0.0, 0.0))
    return SimpleNamespace(
        stream=StreamOptions(frames=None if correction.is_identity else correction, **stream),
        outputs=frozenset(outputs))


def new_pipeline(notes: List[str]) -> SinglePipeline:
    """Return an Imu pipeline whose targets are the output names."""
    return SinglePipeline('imu', {name: name for name in TYPES}, '<node>: singularity',
                          lambda data: data, on_note=notes.append)


def imu(rotation: Rotation, covariance: Any = None, gyro: Any = (0.0, 0.0, 0.0),
        gyro_covariance0: float = 0.0) -> bytes:
    """Return a serialized Imu of ``rotation`` with an orientation covariance and a gyro."""
    msg = Imu()
    msg.header.stamp.sec = 7
    msg.header.frame_id = 'imu_link'
    o = msg.orientation
    o.x, o.y, o.z, o.w = rotation.as_quat()
    if covariance is not None:
        msg.orientation_covariance = [float(v) for v in np.ravel(covariance)]
    v = msg.angular_velocity
    v.x, v.y, v.z = gyro
    msg.angular_velocity_covariance[0] = gyro_covariance0
    msg.linear_acceleration.z = 9.81
    return serialize_message(msg)


def run(data: bytes, the_settings: Any, notes: Any = None, pipeline: Any = None) -> dict:
    """Return the publications of one Imu by output name, deserialized."""
    pipeline = pipeline or new_pipeline([] if notes is None else notes)
    out = pipeline.process(data, the_settings, lambda: b'')
    return {name: deserialize_message(raw, _msg_type_of(TYPES[name])) for name, raw in out}


def random_covariance(rng: np.random.Generator) -> np.ndarray:
    """Return a random positive definite 3x3 covariance of a few milliradians."""
    a = rng.normal(scale=0.01, size=(3, 3))
    return a @ a.T + 1e-6 * np.eye(3)


def xyz(v: Any) -> np.ndarray:
    return np.array([v.x, v.y, v.z])


def test_the_worked_case_pitch_30_and_a_yaw_rate() -> None:
    """At roll 0 and pitch 30 deg, omega (0, 0, 0.1) gives 0.1 tan 30, 0, 0.1 / cos 30."""
    r = Rotation.from_euler('xyz', [0.0, 30.0, 0.0], degrees=True)
    out = run(imu(r, np.diag([1e-4, 1e-4, 1e-4]), gyro=(0.0, 0.0, 0.1)), settings())
    assert xyz(out['euler_rate'].vector) == pytest.approx(
        [0.1 * math.tan(math.radians(30.0)), 0.0, 0.1 / math.cos(math.radians(30.0))],
        abs=1e-12)
    assert out['euler_rate'].header.stamp.sec == 7
    assert out['euler_rate'].header.frame_id == 'imu_link'


@pytest.mark.parametrize('sequence', ['xyz', 'zyx', 'XYZ', 'ZYX', 'xzy', 'zxz', 'XYX'])
@pytest.mark.parametrize('seed', [1, 2, 3])
def test_ned_frd_imu_covariance_and_rates_match_scipy_differences(sequence: str,
                                                                  seed: int) -> None:
    rng = np.random.default_rng(seed)
    r_in = Rotation.random(random_state=seed)
    covariance = random_covariance(rng)
    gyro = rng.normal(size=3)
    a = vector_matrix('frd', [0.0, 0.0, 0.0])
    r_out = Rotation.from_matrix(world_matrix('ned') @ r_in.as_matrix() @ a.T)
    if abs(math.cos(r_out.as_euler(sequence)[1])) < 0.2 and sequence[0] != sequence[2]:
        pytest.skip('too near gimbal lock for differences')
    out = run(imu(r_in, covariance, gyro), settings(world='ned', body='frd',
                                                    sequence=sequence))
    j = body_jacobian(r_out, sequence)
    expected = j @ (a @ covariance @ a.T) @ j.T
    got = np.array(out['euler_covariance'].data).reshape(3, 3)
    assert got == pytest.approx(expected, rel=1e-6, abs=1e-12)
    assert [d.label for d in out['euler_covariance'].layout.dim] == ['rows', 'cols']
    assert xyz(out['euler_stddev'].vector) == pytest.approx(
        np.sqrt(np.diag(expected)), rel=1e-6)
    assert xyz(out['euler_rate'].vector) == pytest.approx(
        body_rates(r_out, a @ gyro, sequence), rel=1e-5, abs=1e-9)


def test_degrees_scale_the_covariance_by_the_square() -> None:
    r = Rotation.from_euler('xyz', [10.0, 20.0, 30.0], degrees=True)
    data = imu(r, np.diag([1e-4, 2e-4, 3e-4]), gyro=(0.1, 0.2, 0.3))
    rad = run(data, settings())
    deg = run(data, settings(angle_unit='deg'))
    s = 180.0 / math.pi
    assert np.array(deg['euler_covariance'].data) == pytest.approx(
        np.array(rad['euler_covariance'].data) * s * s, rel=1e-12)
    assert xyz(deg['euler_stddev'].vector) == pytest.approx(
        xyz(rad['euler_stddev'].vector) * s, rel=1e-12)
    assert xyz(deg['euler_rate'].vector) == pytest.approx(
        xyz(rad['euler_rate'].vector) * s, rel=1e-12)


@pytest.mark.parametrize('covariance, said', [
    ([0.0] * 9, 'unknown'),
    ([1e-4, 0.0, 0.0, 0.0, -1e-4, 0.0, 0.0, 0.0, 1e-4], 'not a covariance'),
])
def test_a_covariance_rep_145_calls_unknown_or_that_is_none_gives_no_figure(
        covariance: list, said: str) -> None:
    """-1 in [0] (REP 145 "not present") says the Imu has no orientation: skipped whole."""
    notes: List[str] = []
    pipeline = new_pipeline(notes)
    r = Rotation.from_euler('xyz', [10.0, 20.0, 30.0], degrees=True)
    for _ in range(3):
        out = run(imu(r, covariance, gyro=(0.0, 0.0, 0.1)), settings(), pipeline=pipeline)
        assert set(out) == {'euler', 'euler_rate'}
    assert pipeline.counts.no_euler_covariance == 3
    assert pipeline.counts.converted == 3
    assert len(notes) == 1 and said in notes[0], notes


def test_an_angular_velocity_flagged_absent_gives_no_rates() -> None:
    notes: List[str] = []
    pipeline = new_pipeline(notes)
    r = Rotation.from_euler('xyz', [10.0, 20.0, 30.0], degrees=True)
    for _ in range(2):
        out = run(imu(r, np.eye(3) * 1e-4, gyro=(0.0, 0.0, 0.1), gyro_covariance0=-1.0),
                  settings(), pipeline=pipeline)
        assert set(out) == {'euler', 'euler_covariance', 'euler_stddev'}
    assert pipeline.counts.no_euler_rate == 2
    assert len(notes) == 1 and 'angular_velocity_covariance' in notes[0]


@pytest.mark.parametrize('pitch', [90.0, 89.9, -90.0])
def test_near_gimbal_lock_no_figure_is_published_and_the_status_says_why(pitch: float
                                                                         ) -> None:
    pipeline = new_pipeline([])
    r = Rotation.from_euler('xyz', [5.0, pitch, 0.0], degrees=True)
    out = run(imu(r, np.eye(3) * 1e-4, gyro=(0.1, 0.2, 0.3)), settings(), pipeline=pipeline)
    assert set(out) == {'euler', 'singularity'}
    assert 'gimbal lock' in out['singularity'].status[0].message
    assert all(math.isfinite(v) for v in xyz(out['euler'].vector))
    assert pipeline.counts.euler_withheld_near_lock == 1


def test_without_the_imu_output_the_imu_is_not_republished() -> None:
    r = Rotation.from_euler('xyz', [10.0, 20.0, 30.0], degrees=True)
    out = run(imu(r, np.eye(3) * 1e-4), settings(outputs=('euler', 'euler_stddev')))
    assert set(out) == {'euler', 'euler_stddev'}
    with_imu = run(imu(r, np.eye(3) * 1e-4), settings(outputs=('euler_stddev', 'imu')))
    assert list(with_imu) == ['euler_stddev', 'imu']


def test_an_imu_without_orientation_publishes_no_figure() -> None:
    pipeline = new_pipeline([])
    r = Rotation.identity()
    out = run(imu(r, [-1.0] + [0.0] * 8, gyro=(0.0, 0.0, 0.1)), settings(),
              pipeline=pipeline)
    assert out == {}
    assert pipeline.counts.skipped_no_orientation == 1


def test_an_angular_velocity_too_large_for_a_rate_gives_no_rate_and_no_error() -> None:
    notes: List[str] = []
    pipeline = new_pipeline(notes)
    r = Rotation.from_euler('xyz', [10.0, 88.0, 30.0], degrees=True)
    out = run(imu(r, np.eye(3) * 1e-4, gyro=(1e308, 1e308, 1e308)), settings(),
              notes, pipeline)
    assert 'euler_rate' not in out and 'euler' in out
    assert pipeline.counts.no_euler_rate == 1 and 'too large' in notes[0]
