"""
Whole messages through the one pipeline of the node and the bag, against scipy, with no DDS.

For every input type republished whole (Odometry, PoseStamped, PoseWithCovarianceStamped,
TransformStamped, Imu, MagneticField) and the frames NED/FRD, NWU/FLU and ENU/FRD with a
mounting of (30, -20, 45) degrees, with random rotations, vectors and covariances: every
field of the whole output is scipy's composition (docs/frames_whole.md): the orientation
``W R_in A^T``, positions ``W p``, body vectors ``A v``, 3x3 body covariances ``A S A^T``,
6x6 pose covariances ``blockdiag(W, W)`` and twist covariances ``blockdiag(A, A)``, symmetric
and positive semi-definite when the input's are. The physical cases a user checks, mavros'
covariance example, the REP 105 frame ids, non-finite fields rejected only when the whole
output is on, and the Euler uncertainty of Odometry and PoseWithCovarianceStamped (world
side) against differences of scipy.
"""

import math
from types import SimpleNamespace
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.outputs import outputs_of
from rot_convert.cdr.whole import LAYOUTS
from rot_convert.core.frames import frame_correction
from rot_convert.core.stream import StreamOptions
from rot_convert.pipeline import create_pipeline
from rot_convert.pipeline.whole import non_finite_field
from rot_convert.pipeline.whole import output_values
from scipy.spatial.transform import Rotation
from support.euler_reference import body_rates
from support.euler_reference import world_jacobian
from support.typed import _msg_type_of
from support.whole_fields import typed_message
from support.whole_fields import values_of
from test_pipeline_frames import vector_matrix
from test_pipeline_frames import world_matrix

#: (input_world_frame, input_body_frame, mounting_rpy_deg) of the cases.
FRAMES = [('ned', 'frd', (0.0, 0.0, 0.0)), ('nwu', 'flu', (0.0, 0.0, 0.0)),
          ('enu', 'frd', (30.0, -20.0, 45.0))]
WHOLE_TYPES = sorted(LAYOUTS)


def settings(outputs: Sequence[str], frames: Optional[tuple] = None, **stream: Any) -> Any:
    """Return what the pipeline reads of the settings."""
    correction = frame_correction(*frames) if frames else None
    return SimpleNamespace(outputs=frozenset(outputs), stream=StreamOptions(
        frames=None if correction is None or correction.is_identity else correction,
        **stream))


def new_pipeline(input_type: str, notes: Optional[List[str]] = None, **ids: str) -> Any:
    targets = {o.topic: o.topic for o in outputs_of(input_type)}
    return create_pipeline(input_type, targets, '<node>: singularity', lambda data: data,
                           on_note=None if notes is None else notes.append, **ids)


def run(pipeline: Any, msg: Any, chosen: Any) -> Dict[str, Any]:
    """Return the publications of one typed message, deserialized by rclpy."""
    types = {o.topic: o.type_name for o in outputs_of(pipeline.input_type)}
    return {topic: deserialize_message(data, _msg_type_of(types[topic]))
            for topic, data in pipeline.process(serialize_message(msg), chosen,
                                                lambda: b'')}


def random_covariance(rng: np.random.Generator, n: int) -> np.ndarray:
    """Return a random symmetric positive definite n x n covariance."""
    a = rng.normal(size=(n, n))
    return a @ a.T + 0.1 * np.eye(n)


def random_values(input_type: str, rng: np.random.Generator) -> Tuple[float, ...]:
    """Return the doubles of a random message: a unit orientation, vectors, covariances."""
    values: List[float] = []
    for f in LAYOUTS[input_type].fields:
        n = f.end - f.start
        if f.role == 'orientation':
            values.extend(Rotation.random(random_state=rng).as_quat())
        elif n in (9, 36):
            values.extend(random_covariance(rng, int(math.isqrt(n))).ravel())
        else:
            values.extend(rng.normal(scale=5.0, size=n))
    return tuple(float(v) for v in values)


def expected_values(input_type: str, values: Tuple[float, ...], frames: tuple) -> np.ndarray:
    """Return every double of the whole output, composed with scipy's matrices."""
    world, body, mounting = frames
    w, a = world_matrix(world), vector_matrix(body, list(mounting))
    out = []
    for f in LAYOUTS[input_type].fields:
        v = np.array(values[f.start:f.end])
        if f.role == 'orientation':
            r = w @ Rotation.from_quat(v).as_matrix() @ a.T
            q = Rotation.from_matrix(r).as_quat()
            out.extend(q if np.dot(q, v) >= 0 else -q)   # the sign is the output's: compared
        elif f.role == 'world_vector':
            out.extend(w @ v)
        elif f.role == 'body_vector':
            out.extend(a @ v)
        elif f.role == 'body_covariance':
            out.extend((a @ v.reshape(3, 3) @ a.T).ravel())
        else:
            t = np.kron(np.eye(2), w if f.role == 'world_covariance' else a)
            out.extend((t @ v.reshape(6, 6) @ t.T).ravel())
    return np.array(out)


@pytest.mark.parametrize('frames', FRAMES, ids=lambda f: f'{f[0]}-{f[1]}-{f[2][0]:g}')
@pytest.mark.parametrize('input_type', WHOLE_TYPES)
def test_every_field_of_the_whole_output_is_scipys_composition(input_type: str,
                                                               frames: tuple) -> None:
    rng = np.random.default_rng(sum(map(ord, input_type)) + len(frames[0]))
    layout = LAYOUTS[input_type]
    pipeline = new_pipeline(input_type)
    for _ in range(25):
        values = random_values(input_type, rng)
        msg = typed_message(input_type, values, 5, 6, 'odom',
                            'imu_link' if layout.child_frame else None)
        out = run(pipeline, msg, settings((input_type,), frames))
        got = np.array(values_of(input_type, out[input_type]))
        want = expected_values(input_type, values, frames)
        orientation = layout.role_of('orientation')
        if orientation is not None:
            o = slice(orientation.start, orientation.end)
            got[o] *= np.sign(np.dot(got[o], want[o]))     # q and -q are one rotation
        assert np.allclose(got, want, rtol=0, atol=1e-9 * max(1.0, np.abs(want).max()))
        for f in layout.fields:
            if f.role.endswith('covariance'):       # symmetric, positive semi-definite
                n = int(math.isqrt(f.end - f.start))
                c = got[f.start:f.end].reshape(n, n)
                assert np.allclose(c, c.T, rtol=0, atol=1e-12 * np.abs(c).max())
                assert np.linalg.eigvalsh((c + c.T) / 2).min() > -1e-9


@pytest.mark.parametrize('input_type', WHOLE_TYPES)
def test_with_the_frames_at_their_defaults_the_whole_output_is_the_input(
        input_type: str) -> None:
    values = random_values(input_type, np.random.default_rng(3))
    layout = LAYOUTS[input_type]
    msg = typed_message(input_type, values, 1, 2, 'map', 'base' if layout.child_frame else None)
    out = run(new_pipeline(input_type), msg, settings((input_type,)))
    got = values_of(input_type, out[input_type])
    orientation = layout.role_of('orientation')
    if orientation is None:
        assert got == values
    else:   # the converted orientation: the input's to rounding, the rest bit for bit
        o = slice(orientation.start, orientation.end)
        assert got[:o.start] == values[:o.start] and got[o.stop:] == values[o.stop:]
        assert np.allclose(got[o], values[o], rtol=0, atol=1e-15)
    assert out[input_type].header.frame_id == 'map'


def odometry(position: Any = (0.0, 0.0, 0.0), linear: Any = (0.0, 0.0, 0.0),
             xyzw: Any = (0.0, 0.0, 0.0, 1.0)) -> Any:
    values = (tuple(position) + tuple(xyzw) + (0.0,) * 36 + tuple(linear) + (0.0,) * 39)
    return typed_message('odometry', values, 7, 8, 'odom_ned', 'base_frd')


def test_a_vehicle_10_m_north_and_2_m_up_is_at_enu_0_10_2() -> None:
    out = run(new_pipeline('odometry'), odometry(position=(10.0, 0.0, -2.0)),
              settings(('odometry',), ('ned', 'frd', (0.0, 0.0, 0.0))))
    p = out['odometry'].pose.pose.position
    assert (p.x, p.y, p.z) == (0.0, 10.0, 2.0)


def test_flying_north_at_5_m_s_is_5_0_0_in_the_flu_body() -> None:
    # Heading north, level: identity in NED/FRD; ENU/FLU yaw +90 degrees.
    out = run(new_pipeline('odometry'), odometry(linear=(5.0, 0.0, 0.0)),
              settings(('odometry', 'euler'), ('ned', 'frd', (0.0, 0.0, 0.0)),
                       angle_unit='deg'))
    v = out['odometry'].twist.twist.linear
    assert (v.x, v.y, v.z) == (5.0, 0.0, 0.0)
    assert out['euler'].vector.z == pytest.approx(90.0, abs=1e-12)


def test_a_frd_magnetometer_reading_comes_out_flu_with_y_and_z_negated() -> None:
    values = (0.2, -0.05, 0.4) + tuple(float(v) for v in np.diag([1e-4, 2e-4, 3e-4]).ravel())
    msg = typed_message('magnetic_field', values, 1, 2, 'mag_link')
    pipeline = new_pipeline('magnetic_field', output_frame_id='base_link')
    out = run(pipeline, msg, settings(('magnetic_field',), ('ned', 'frd', (0.0, 0.0, 0.0))))
    field = out['magnetic_field']
    m = field.magnetic_field
    assert (m.x, m.y, m.z) == (0.2, 0.05, -0.4)
    assert list(field.magnetic_field_covariance) == list(values[3:])   # diagonal: unchanged
    assert field.header.frame_id == 'base_link' and field.header.stamp.sec == 1
    assert pipeline.counts.converted == 1 and set(out) == {'magnetic_field'}


def test_mavros_covariance_example_under_a_half_turn_about_x() -> None:
    # mavros PR 1998: P under a half turn about x is R P R^T, never P R. FRD is a half turn
    # about x of the body: the twist covariance's linear block.
    p = np.array([[.1, .2, .3], [.2, .4, .5], [.3, .5, .6]])
    twist_covariance = np.zeros((6, 6))
    twist_covariance[:3, :3] = p
    values = (0.0,) * 3 + (0.0, 0.0, 0.0, 1.0) + (0.0,) * 42 + tuple(twist_covariance.ravel())
    msg = typed_message('odometry', values, 0, 0, 'odom', 'base')
    flipped = settings(('odometry',), ('enu', 'frd', (0.0, 0.0, 0.0)))
    out = run(new_pipeline('odometry'), msg, flipped)
    got = np.array(out['odometry'].twist.covariance).reshape(6, 6)[:3, :3]
    r = Rotation.from_euler('x', 180.0, degrees=True).as_matrix()
    assert np.array_equal(got, np.round(r @ p @ r.T, 15) + 0.0)
    assert np.array_equal(got, got.T)
    assert np.allclose(np.linalg.eigvalsh(got), np.linalg.eigvalsh(p), rtol=0, atol=1e-15)
    assert not np.allclose(got, p @ r)          # the asymmetric mistake
    shifted = p + 0.06 * np.eye(3)              # positive semi-definite: stays so
    t = np.zeros((6, 6))
    t[:3, :3] = shifted
    msg = typed_message('odometry', values[:49] + tuple(t.ravel()), 0, 0, 'odom', 'base')
    flipped = settings(('odometry',), ('enu', 'frd', (0.0, 0.0, 0.0)))
    out = run(new_pipeline('odometry'), msg, flipped)
    got = np.array(out['odometry'].twist.covariance).reshape(6, 6)[:3, :3]
    assert np.linalg.eigvalsh(got).min() >= 0.0


@pytest.mark.parametrize('input_type', WHOLE_TYPES)
def test_an_all_zero_covariance_stays_all_zeros(input_type: str) -> None:
    values = list(random_values(input_type, np.random.default_rng(5)))
    covariances = [f for f in LAYOUTS[input_type].fields if f.end - f.start in (9, 36)]
    for f in covariances:
        values[f.start:f.end] = [0.0] * (f.end - f.start)
    layout = LAYOUTS[input_type]
    msg = typed_message(input_type, tuple(values), 0, 0, 'm', 'c' if layout.child_frame else None)
    out = run(new_pipeline(input_type), msg, settings((input_type,), FRAMES[2]))
    got = values_of(input_type, out[input_type])
    for f in covariances:
        assert all(v == 0.0 and math.copysign(1.0, v) == 1.0 for v in got[f.start:f.end])


@pytest.mark.parametrize('input_type, ids, header, child', [
    ('odometry', {'output_frame_id': 'base_link', 'output_world_frame_id': 'odom'},
     'odom', 'base_link'),
    ('transform', {'output_frame_id': 'base_link', 'output_world_frame_id': 'odom'},
     'odom', 'base_link'),
    ('odometry', {'output_frame_id': 'base_link'}, 'odom_ned', 'base_link'),
    ('transform', {'output_world_frame_id': 'map'}, 'map', 'base_frd'),
    ('pose', {'output_frame_id': 'base_link', 'output_world_frame_id': 'map'}, 'map', None),
    ('pose_with_covariance', {'output_frame_id': 'base_link'}, 'odom_ned', None),
    ('imu', {'output_frame_id': 'base_link', 'output_world_frame_id': 'map'},
     'base_link', None),
    ('magnetic_field', {'output_world_frame_id': 'map'}, 'odom_ned', None),
])
def test_frame_ids_go_where_rep_105_puts_them(input_type: str, ids: dict, header: str,
                                              child: Optional[str]) -> None:
    layout = LAYOUTS[input_type]
    values = random_values(input_type, np.random.default_rng(1))
    msg = typed_message(input_type, values, 3, 4, 'odom_ned',
                        'base_frd' if layout.child_frame else None)
    outputs = (input_type,) + (('euler',) if layout.role_of('orientation') else ())
    out = run(new_pipeline(input_type, **ids), msg, settings(outputs, FRAMES[0]))
    for name, message in out.items():
        assert message.header.frame_id == header, name
        assert message.header.stamp.sec == 3
    if child is not None:
        assert out[input_type].child_frame_id == child


@pytest.mark.parametrize('input_type', WHOLE_TYPES)
def test_a_non_finite_field_rejects_the_message_when_the_whole_output_is_on(
        input_type: str) -> None:
    layout = LAYOUTS[input_type]
    for f in layout.fields:
        if f.role == 'orientation':
            continue
        for bad in (math.nan, math.inf, -math.inf):
            values = list(random_values(input_type, np.random.default_rng(2)))
            values[f.end - 1] = bad
            msg = typed_message(input_type, tuple(values), 0, 0, 'm',
                                'c' if layout.child_frame else None)
            pipeline = new_pipeline(input_type)
            out = run(pipeline, msg, settings((input_type,), FRAMES[1]))
            assert set(out) == {'singularity'}, (f.name, out)
            status = out['singularity'].status[0]
            assert status.level == b'\x02' and f.name in status.message, status.message
            assert ('reason', 'non_finite') in [(kv.key, kv.value) for kv in status.values]
            assert pipeline.counts.rejected.get('non_finite') == 1
            if layout.role_of('orientation') is not None:
                # Without the whole output the orientation alone is read, and converted.
                pipeline = new_pipeline(input_type)
                out = run(pipeline, msg, settings(('quaternion',), FRAMES[1]))
                assert 'quaternion' in out and pipeline.counts.converted == 1


def test_non_finite_field_finds_the_field_and_ignores_the_orientation() -> None:
    layout = LAYOUTS['odometry']
    values = [0.0] * 85
    values[3] = math.nan                    # the orientation: the conversion's to reject
    assert non_finite_field(layout, tuple(values)) is None
    values[50] = math.inf
    assert non_finite_field(layout, tuple(values)).name == 'twist_covariance'
    big = [1e308] * 85                      # finite values whose sum overflows
    assert non_finite_field(layout, tuple(big)) is None


def test_output_values_of_the_identity_and_no_new_orientation_is_the_input_itself() -> None:
    values = random_values('odometry', np.random.default_rng(0))
    assert output_values(LAYOUTS['odometry'], values, frame_correction()) is values


# --- the Euler uncertainty of Odometry and PoseWithCovarianceStamped (world side) ----------

@pytest.mark.parametrize('input_type', ['odometry', 'pose_with_covariance'])
@pytest.mark.parametrize('frames', FRAMES[:2], ids=lambda f: f'{f[0]}-{f[1]}')
def test_the_euler_covariance_of_a_pose_is_j_sigma_jt_about_the_fixed_axes(
        input_type: str, frames: tuple) -> None:
    rng = np.random.default_rng(11)
    layout = LAYOUTS[input_type]
    cov_field = layout.role_of('world_covariance')
    pipeline = new_pipeline(input_type)
    for _ in range(10):
        values = list(random_values(input_type, rng))
        msg = typed_message(input_type, tuple(values), 0, 0, 'odom',
                            'base' if layout.child_frame else None)
        out = run(pipeline, msg, settings(('euler', 'euler_covariance', 'euler_stddev',
                                           'euler_rate', input_type), frames,
                                          sequence='ZYX'))
        if 'euler_covariance' not in out:   # near lock: withheld (counted)
            continue
        whole = values_of(input_type, out[input_type])
        o = layout.role_of('orientation')
        r_out = Rotation.from_quat(whole[o.start:o.end])
        sigma = np.array(whole[cov_field.start:cov_field.end]).reshape(6, 6)[3:, 3:]
        j = world_jacobian(r_out, 'ZYX')
        want = j @ sigma @ j.T
        got = np.array(out['euler_covariance'].data).reshape(3, 3)
        assert np.allclose(got, want, rtol=1e-5, atol=1e-7 * np.abs(want).max())
        s = out['euler_stddev'].vector
        assert np.allclose([s.x, s.y, s.z], np.sqrt(np.diag(got)), rtol=1e-12)
        if input_type == 'odometry':
            a = layout.field('angular')
            omega = np.array(whole[a.start:a.end])
            rates = out['euler_rate'].vector
            assert np.allclose([rates.x, rates.y, rates.z], body_rates(r_out, omega, 'ZYX'),
                               rtol=1e-5, atol=1e-6)
        else:
            assert 'euler_rate' not in out


@pytest.mark.parametrize('input_type', ['imu', 'odometry', 'pose_with_covariance'])
@pytest.mark.parametrize('frames', FRAMES, ids=lambda f: f'{f[0]}-{f[1]}-{f[2][0]:g}')
def test_the_euler_uncertainty_is_the_same_with_and_without_the_whole_output(
        input_type: str, frames: tuple) -> None:
    # Without the whole output the covariance's 3x3 block alone is taken to the output
    # frames; with it, the block of the whole rotated field: the same numbers, bit for bit.
    rng = np.random.default_rng(5)
    alone, beside = new_pipeline(input_type), new_pipeline(input_type)
    asked = ('euler_covariance', 'euler_stddev') + (
        ('euler_rate',) if input_type != 'pose_with_covariance' else ())
    compared = 0
    for _ in range(10):
        values = random_values(input_type, rng)
        child = 'base' if LAYOUTS[input_type].child_frame else None
        msg = typed_message(input_type, values, 0, 0, 'odom', child)
        a = run(alone, msg, settings(asked, frames, sequence='ZYX'))
        b = run(beside, msg, settings(asked + (input_type,), frames, sequence='ZYX'))
        assert set(b) - set(a) == {input_type}
        for topic in a:
            assert serialize_message(a[topic]) == serialize_message(b[topic]), topic
        compared += 'euler_covariance' in a
    assert compared >= 5


def test_a_pose_covariance_without_a_rotation_block_gives_no_euler_covariance() -> None:
    notes: List[str] = []
    pipeline = new_pipeline('pose_with_covariance', notes)
    values = (1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0) + (0.0,) * 36
    msg = typed_message('pose_with_covariance', values, 0, 0, 'map')
    for _ in range(2):
        out = run(pipeline, msg, settings(('euler', 'euler_covariance', 'euler_stddev')))
        assert set(out) == {'euler'}
    assert pipeline.counts.no_euler_covariance == 2
    assert notes == ['no Euler covariance for a PoseWithCovarianceStamped whose pose '
                     'covariance (its rotation block) is all zeros ("unknown", REP 145)']


def test_a_magnetic_field_input_publishes_its_field_by_default() -> None:
    from rot_convert.node.params import PARAMETERS
    from rot_convert.node.settings import settings_from_values
    values = {name: row.default for name, row in PARAMETERS.items()}
    values['input_type'] = 'magnetic_field'
    assert settings_from_values(values).outputs == {'magnetic_field'}
    values['outputs'] = ['euler', 'magnetic_field']      # said at start-up, not refused
    assert settings_from_values(values).outputs == {'euler', 'magnetic_field'}
    assert INPUTS['magnetic_field'].carries == 'vector'


@pytest.mark.parametrize('frames', [None, FRAMES[0]])
def test_a_pose_of_a_pose_array_with_a_non_finite_position_is_rejected_alone(
        frames: Optional[tuple]) -> None:
    from geometry_msgs.msg import Pose
    from geometry_msgs.msg import PoseArray
    array = PoseArray()
    array.header.frame_id = 'map'
    for k, position in enumerate([(1.0, 2.0, 3.0), (math.nan, 0.0, 0.0), (0.0, math.inf, 0.0),
                                  (4.0, 5.0, 6.0)]):
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = position
        pose.orientation.z, pose.orientation.w = math.sin(0.1 * k), math.cos(0.1 * k)
        array.poses.append(pose)
    array.poses[2].orientation.w = math.nan         # rejected for its orientation first
    pipeline = new_pipeline('pose_array')
    out = run(pipeline, array, settings(('quaternion', 'euler'), frames))
    poses = out['quaternions'].poses
    for i in (1, 2):
        p, o = poses[i].position, poses[i].orientation
        assert (p.x, p.y, p.z, o.x, o.y, o.z, o.w) == (0.0,) * 7
    assert [list(out['euler_array'].data[3 * i:3 * i + 3]) for i in (1, 2)] == [[0.0] * 3] * 2
    statuses = out['singularity'].status
    assert [s.hardware_id for s in statuses] == ['map[1]', 'map[2]']
    assert 'expected a finite position (x, y, z), got (nan, 0.0, 0.0)' in statuses[0].message
    assert 'quaternion' in statuses[1].message
    rejected = pipeline.counts.rejected
    assert rejected['non_finite'] == 2 and sum(rejected.values()) == 2
    assert pipeline.counts.converted == 2
    values = [v for pose in poses for v in (pose.position.x, pose.position.y,
                                            pose.position.z)]
    assert all(map(math.isfinite, values))
    if frames is not None:       # NED: north is y, down is -z in ENU
        assert (poses[3].position.x, poses[3].position.y, poses[3].position.z) == (
            5.0, 4.0, -6.0)
