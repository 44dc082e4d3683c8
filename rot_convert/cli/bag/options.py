"""
The command line of ``rot-convert bag``: its usage text, :class:`BagOptions` and their parsing.

The options are scanned as :mod:`rot_convert.cli.options` says, as ``rot-convert``'s are;
:class:`BagError` is what makes the command stop with exit status 2 (beside a UsageError),
from a bad option here or an input the run cannot use.
"""

from pathlib import Path
import sys
from typing import Any, Dict, List, Optional, Sequence, Tuple

from rot_convert.cdr.outputs import OUTPUT_NAMES
from rot_convert.cli.bag import topics
from rot_convert.cli.options import FRAME_OPTIONS
from rot_convert.cli.options import scan
from rot_convert.cli.options import sequence_option
from rot_convert.cli.options import sign_option
from rot_convert.core.convention import describe_convention
from rot_convert.core.frames import frame_correction
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.stream import StreamOptions

USAGE = """\
usage: rot-convert bag INPUT OUTPUT [--topic TOPIC[:INPUT_TYPE]]... [--sequence SEQ]
                       [--degrees] [--quaternion-sign keep|positive_w|continuous] [--unwrap]
                       [--storage mcap|sqlite3] [--plot DIR] [--csv DIR] [--json] [--force]
                       [--input-world-frame F] [--input-body-frame F]
                       [--mounting-rpy-deg R P Y] [--output-frame-id ID]
                       [--output-world-frame-id ID] [--outputs NAMES]

Convert every orientation of a rosbag2 bag as the converter node would, into a new bag.

arguments:
  INPUT                      a bag directory (with metadata.yaml), or a .mcap or .db3 file
  OUTPUT                     the bag to write: every input topic unchanged, plus for each
                             converted topic T: T/quaternion, T/euler, T/axis_angle and
                             T/singularity (PoseArray: T/quaternions, T/euler_array,
                             T/axis_angle_array, T/singularity; TFMessage: T/<child frame>/...)

options:
  --topic TOPIC[:TYPE]       convert only the named topics (repeat it); TYPE is the node's
                             input_type, needed for Vector3Stamped (euler or axis_angle) and
                             Float64MultiArray (matrix). Default: every topic of a type the
                             node accepts, and tf2_msgs/msg/TFMessage
  --sequence SEQ             Euler sequence (default xyz; lower case extrinsic, upper case
                             intrinsic, alias rpy)
  --degrees                  Euler angles in degrees (output and euler input)
  --quaternion-sign POLICY   keep (default), positive_w or continuous
  --unwrap                   keep each Euler angle continuous instead of wrapping at +-pi
  --input-world-frame FRAME  world axes of the input: enu (default), ned or nwu
  --input-body-frame FRAME   body axes of the input: flu (default) or frd
  --mounting-rpy-deg R P Y   roll, pitch, yaw in degrees (extrinsic x, y, z) of the sensor
                             relative to the output body (default 0 0 0)
  --output-frame-id ID       frame_id of the output body frame: the header of the outputs
                             of Imu and MagneticField topics, the child_frame_id of
                             Odometry and Transform (default: the input's)
  --output-world-frame-id ID frame_id of the output world frame: the header of the outputs
                             of every other topic (default: the input's)
                             With any of these five, every output is in ENU and the output
                             body frame as the node's, and each topic T of Imu, Odometry,
                             PoseStamped, PoseWithCovarianceStamped, TransformStamped or
                             MagneticField also gets the whole message in those frames:
                             T/imu, T/odometry, T/pose, T/pose_with_covariance, T/transform,
                             T/magnetic_field (MagneticField topics are converted only then,
                             or when named with --topic)
  --outputs NAMES            the outputs of every topic, comma-separated, as the node's
                             outputs parameter: quaternion, euler, axis_angle, matrix,
                             euler_covariance, euler_stddev, euler_rate and the whole
                             messages imu ... magnetic_field; each topic writes those its
                             type gives, and T/singularity (default: quaternion, euler,
                             axis_angle, and the whole message with a frame option)
  --storage mcap|sqlite3     storage of OUTPUT (default mcap)
  --plot DIR                 one PNG per converted topic in DIR
  --csv DIR                  one CSV per converted topic in DIR
  --json                     print the summary as one JSON object
  --force                    replace an existing OUTPUT
  -h, --help                 show this help and exit
  --                         end of the options: every later argument is INPUT or OUTPUT
"""

STORAGES = ('mcap', 'sqlite3')


class BagError(Exception):
    """Raise for what makes the command stop with exit status 2 (beside a UsageError)."""


class BagOptions:
    """The parsed command line of ``rot-convert bag``."""

    def __init__(self) -> None:
        self.input: Optional[Path] = None
        self.output: Optional[Path] = None
        self.topics: List[Tuple[str, Optional[str]]] = []
        self.sequence = 'xyz'
        self.degrees = False
        self.sign = 'keep'
        self.unwrap = False
        self.storage = 'mcap'
        self.plot: Optional[Path] = None
        self.csv: Optional[Path] = None
        self.json = False
        self.force = False
        self.frames: Dict[str, Any] = {}    # frame_correction's keywords given
        self.output_frame_id = ''
        self.output_world_frame_id = ''
        self.outputs: Optional[Tuple[str, ...]] = None     # --outputs given

    @property
    def frames_given(self) -> bool:
        """Return True when a frame option was given: topics then get their whole message."""
        return bool(self.frames or self.output_frame_id or self.output_world_frame_id)

    def correction(self) -> FrameCorrection:
        """Return the frame correction of the frame options (the identity by default)."""
        return frame_correction(**self.frames)

    def stream_options(self) -> StreamOptions:
        """Return the conversion settings, as the node's parameters would give them."""
        correction = self.correction()
        return StreamOptions(sequence=self.sequence, sign=self.sign, unwrap=self.unwrap,
                             angle_unit='deg' if self.degrees else 'rad',
                             frames=None if correction.is_identity else correction)

    def convention(self) -> str:
        """Describe the settings in one line, as the node does."""
        return describe_convention(self.stream_options())


_FLAGS = ('--degrees', '--unwrap', '--json', '--force')
_VALUED = ('--topic', '--sequence', '--quaternion-sign', '--storage', '--plot', '--csv',
           '--output-frame-id', '--output-world-frame-id', '--outputs')


def outputs_option(value: str) -> Tuple[str, ...]:
    """Return the names of an ``--outputs`` value, or raise BagError."""
    names = tuple(name.strip() for name in value.split(',') if name.strip())
    unknown = [name for name in names if name not in OUTPUT_NAMES]
    if not names or unknown:
        raise BagError(f'--outputs {value}: expected names among {", ".join(OUTPUT_NAMES)}'
                       + (f', got {", ".join(unknown)}' if unknown else ''))
    return names


def parse_topic(value: str) -> Tuple[str, Optional[str]]:
    """Return (topic, input_type or None) of a ``--topic`` value."""
    topic, colon, input_type = value.rpartition(':')
    if not colon:
        topic, input_type = value, ''
    elif input_type not in topics.MESSAGE_TYPES:
        raise BagError(
            f'--topic {value}: unknown input type {input_type!r}; expected one of '
            f'{", ".join(topics.MESSAGE_TYPES)}')
    if not topic:
        raise BagError(f'--topic {value!r}: expected a topic name')
    return topic, input_type or None


def parse_arguments(argv: Sequence[str]) -> Optional[BagOptions]:
    """
    Parse the arguments after ``bag``; return None after --help.

    The options are scanned as :mod:`rot_convert.cli.options` says, as ``rot-convert``'s are.
    """
    opts = BagOptions()
    positional: List[str] = []
    for name, value in scan(argv, _FLAGS, _VALUED, 'rot-convert bag --help'):
        if name is None:
            positional.append(value)
        elif name == '--help':
            sys.stdout.write(USAGE)
            return None
        elif name in FRAME_OPTIONS:
            key, checked = value
            opts.frames[key] = checked
        elif name in _FLAGS:
            setattr(opts, name[2:], True)
        elif name == '--topic':
            opts.topics.append(parse_topic(value))
        elif name == '--sequence':
            opts.sequence = sequence_option(value)
        elif name == '--quaternion-sign':
            opts.sign = sign_option(value)
        elif name == '--storage':
            if value not in STORAGES:
                raise BagError(f'--storage must be mcap or sqlite3, got {value!r}')
            opts.storage = value
        elif name == '--output-frame-id':
            opts.output_frame_id = value
        elif name == '--output-world-frame-id':
            opts.output_world_frame_id = value
        elif name == '--outputs':
            opts.outputs = outputs_option(value)
        else:
            setattr(opts, name[2:], Path(value))
    if len(positional) != 2:
        raise BagError(f'expected INPUT and OUTPUT, got {len(positional)} arguments '
                       '(see rot-convert bag --help)')
    opts.input, opts.output = Path(positional[0]), Path(positional[1])
    return opts
