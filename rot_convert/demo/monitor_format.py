"""
What ``monitor`` prints, as pure functions of the converter's messages: no node, no DDS.

* :func:`format_live_line`: the latest conversion of an input, in degrees, with its level;
* :func:`format_singularity`: one singularity report, with how many of its kind were hidden;
  :class:`KindThrottle` holds them back per kind and hides none;
* :func:`status_lines`, :func:`settings_lines`, :func:`format_diagnostics`: the converter's
  conversion status on ``/diagnostics``, its counts and settings;
* :func:`status_names`, :func:`input_of_status`, :func:`converter_of`: which converter and
  which input a status is of;
* :func:`missing_line`, :func:`no_such_input_line`, :func:`array_line`: monitor's own
  one-line notes;
* :func:`input_label`: the short label of an input on its lines.

Every line is at most 100 columns whatever the input (long names, huge numbers).
"""

import math
import re
from typing import Any, Collection, Dict, Hashable, List, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from rot_convert.cdr.outputs import outputs_of
from rot_convert.cdr.outputs import selected
from rot_convert.cdr.outputs import SINGULARITY
from rot_convert.cli.display import fit
from rot_convert.cli.display import fixed
from rot_convert.cli.display import number
from rot_convert.cli.display import relative_time
from rot_convert.cli.display import WIDTH
from rot_convert.node.messages import level_name
from rot_convert.pipeline import names

#: The converter's topics monitor reads, under its name (of the outputs table).
OUTPUT_TOPICS = tuple(o.topic for o in selected('quaternion', ('euler', 'axis_angle')))

#: The Euler uncertainty topics the live line shows when they are published.
UNCERTAINTY_TOPICS = ('euler_stddev', 'euler_rate')

#: Keys of the conversion status that are settings, not counts: shown when they change.
SETTING_KEYS = names.SETTING_KEYS + names.NODE_SETTING_KEYS + (names.LIFECYCLE_STATE_KEY,)

#: Counts shown on the first line of a status summary, zero or not.
MAIN_KEYS = ('received', 'converted', 'rejected')

#: Most columns of the label that names the input of a line with ``input:=*``, ``:`` not
#: counted: a live line with a label this long stays one line.
LABEL_WIDTH = 10

_NUMBER = re.compile(r'[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?', re.IGNORECASE)


def stamp_key(header: Any) -> tuple:
    """Return a hashable key of a header: (sec, nanosec, frame_id)."""
    return (header.stamp.sec, header.stamp.nanosec, header.frame_id)


def input_label(name: str, taken: Collection[str] = ()) -> str:
    """
    Return the label of input ``name`` on its lines: at most :data:`LABEL_WIDTH` columns.

    A longer name keeps its head and tail around a ``~`` (``front_left_imu`` is
    ``front~_imu``), which no input name has, so a label never is another input's name; one
    already in ``taken`` (two long names alike at both ends) ends with ``~2``, ``~3``, ...
    instead. Status lines and the line that says an input is followed name it in full.
    """
    if len(name) <= LABEL_WIDTH:
        return name
    head = LABEL_WIDTH // 2
    label = f'{name[:head]}~{name[head + 1 - LABEL_WIDTH:]}'
    count = 1
    while label in taken:
        count += 1
        label = f'{name[:LABEL_WIDTH - 1 - len(str(count))]}~{count}'
    return label


def format_live_line(euler: Vector3Stamped, axis_angle: Optional[Vector3Stamped],
                     sequence: str, unit: str, level: str, seconds: float,
                     label: str = '', stddev: Optional[Vector3Stamped] = None,
                     rate: Optional[Vector3Stamped] = None) -> List[str]:
    """
    Return the live line: ``seconds`` (since the origin), Euler angles, axis-angle, level.

    ``unit`` is the unit of ``euler`` (``rad`` or ``deg``); the line is in degrees. The
    axis-angle part is left out when ``axis_angle`` is not of the same message. Any numbers
    fit: one too large for its column is written with an exponent.

    ``label`` names the input (``input:=*``): the line then starts with ``label:`` after
    the time, and is narrower to make room for it (no word ``euler`` before the sequence,
    Euler angles in 7 columns, the axis to 2 decimals), so that it stays one line.

    ``stddev`` and ``rate`` (``~/euler_stddev`` and ``~/euler_rate``, in ``unit``) of the
    same message add a second line under the angles: their standard deviations and rates
    in degrees (and per second).
    """
    v = euler.vector
    to_deg = 1.0 if unit == 'deg' else 180.0 / math.pi
    columns, decimals = (7, 2) if label else (8, 3)
    angles = ' '.join(fixed(a * to_deg, columns, 2) for a in (v.x, v.y, v.z))
    prefix = f'{relative_time(seconds)}  ' + (f'{label}: ' if label else '')
    line = f'{prefix}{"" if label else "euler "}{sequence} {angles}'
    if axis_angle is not None and stamp_key(axis_angle.header) == stamp_key(euler.header):
        r = axis_angle.vector
        theta = math.hypot(r.x, r.y, r.z)
        if 0.0 < theta < math.inf:
            axis = ' '.join(fixed(c / theta, decimals + 3, decimals) for c in (r.x, r.y, r.z))
        else:
            axis = 'undefined'
        line += f'  angle {fixed(math.degrees(theta), 6, 2)} axis {axis}'
    lines = fit(f'{line}  {level}', indent=len(prefix))
    key = stamp_key(euler.header)
    parts = []
    for name, value, suffix in (('sigma', stddev, ''), ('rate', rate, '/s')):
        if value is not None and stamp_key(value.header) == key:
            w = value.vector
            parts.append(f'{name} ' + ' '.join(fixed(a * to_deg, columns, 2)
                                               for a in (w.x, w.y, w.z)) + f' deg{suffix}')
    if parts:
        lines.extend(fit(' ' * len(prefix) + '  '.join(parts), indent=len(prefix)))
    return lines


def message_kind(level: str, message: str) -> Tuple[str, ...]:
    """
    Return the kind of a singularity report: its level and the words that name each part.

    A report's message joins its parts with ``'; '``; the kind of a part is its text
    before the first ``':'``, without numbers, at most six words (``'near gimbal lock of
    xyz'``, ``'input rejected (non_finite)'``), so reports that differ only in their figures
    are of one kind and different conditions never are.
    """
    parts = []
    for part in message.split('; '):
        head = _NUMBER.sub('#', part.split(':', 1)[0])
        parts.append(' '.join(head.split()[:6]))
    return (level, *parts)


class KindThrottle:
    """
    Let at most one item of each kind through per ``interval`` seconds, and hide none.

    :meth:`offer` returns ``(item, hidden)`` to print now, or None when the item is held
    back; :meth:`due` returns the held items whose turn has come, each the latest of its
    kind, with ``hidden`` the number of items of that kind that were held and never shown.
    """

    def __init__(self, interval: float) -> None:
        self.interval = interval
        self._last: Dict[Hashable, float] = {}
        self._held: Dict[Hashable, Any] = {}
        self._count: Dict[Hashable, int] = {}

    def offer(self, kind: Hashable, item: Any, now: float) -> Optional[Tuple[Any, int]]:
        """Return ``(item, hidden)`` if ``item`` may be printed now, else hold it."""
        if now - self._last.get(kind, -math.inf) >= self.interval:
            self._last[kind] = now
            self._held.pop(kind, None)
            return item, self._count.pop(kind, 0)
        self._held[kind] = item
        self._count[kind] = self._count.get(kind, 0) + 1
        return None

    def due(self, now: float) -> List[Tuple[Any, int]]:
        """Return the held items whose interval has passed, oldest kind first."""
        ready = []
        for kind in list(self._held):
            if now - self._last[kind] >= self.interval:
                self._last[kind] = now
                ready.append((self._held.pop(kind), self._count.pop(kind) - 1))
        return ready

    def pending(self) -> int:
        """Return how many items are held back or counted and not yet reported."""
        return sum(self._count.values())


def format_singularity(status: DiagnosticStatus, seconds: float, hidden: int = 0,
                       label: str = '') -> List[str]:
    """
    Return the lines of one singularity report, with how many of its kind were hidden.

    ``label`` names the input (``input:=*``): ``label:`` after the time, before the level.
    """
    labelled = f'{label}: ' if label else ''
    prefix = f'{relative_time(seconds)}  {labelled}{level_name(status.level):<5}  '
    text = prefix + status.message
    if status.hardware_id:
        text += f' [{status.hardware_id}]'
    if hidden:
        text += f' (+{hidden} earlier of this kind not shown)'
    return fit(text, indent=len(prefix))


def _count_text(key: str, value: str) -> str:
    if key == 'input rate (Hz)':
        return f'input rate {value} Hz' if value != 'unknown' else 'input rate unknown'
    return f'{key} {value}'


def status_lines(status: DiagnosticStatus, seconds: float) -> List[str]:
    """
    Return the lines of a conversion status without its settings, each at most 100 columns.

    The first line has the time, name, level and message; the next the counts since start
    (``received``, ``converted``, ``rejected``, the input rate), then every other count that
    is not zero.
    """
    values = {kv.key: kv.value for kv in status.values}
    prefix = relative_time(seconds) + '  '
    indent = ' ' * len(prefix)
    head = f'{prefix}{status.name}  {level_name(status.level)}'
    if status.message:
        head += f'  {status.message}'
    counts = [_count_text(k, values[k]) for k in MAIN_KEYS if k in values]
    if 'input rate (Hz)' in values:
        counts.append(_count_text('input rate (Hz)', values['input rate (Hz)']))
    others = [_count_text(k, v) for k, v in values.items()
              if k not in MAIN_KEYS and k not in SETTING_KEYS and k != 'input rate (Hz)'
              and v not in ('0', '', 'False', 'false')]
    lines = fit(head, indent=len(indent) + 2)
    for part in (counts, others):
        if part:
            lines.extend(fit(indent + ', '.join(part), indent=len(indent)))
    return lines


def settings_lines(values: Dict[str, str]) -> List[str]:
    """
    Return the converter's settings from the key/values of its conversion status.

    One line each, unwrapped and not indented: its input, its outputs, their convention,
    the frame conversion, its DDS security, its lifecycle state; a line whose keys are
    missing is left out.
    """
    lines = []
    if 'input type' in values or 'input topic' in values:
        text = (f'converter: input {values.get("input type", "?")} on '
                f'{values.get("input topic", "?")}')
        if 'input publishers' in values:
            text += f' ({values["input publishers"]} publishers)'
        lines.append(text)
    if 'outputs' in values:
        lines.append(f'converter: outputs {values["outputs"]}')
    if 'convention' in values:
        lines.append(f'converter: publishes {values["convention"]}')
    if 'frames' in values:
        lines.append(f'converter: frames {values["frames"]}')
    if 'security' in values:
        lines.append(f'converter: DDS security {values["security"]}')
    if names.LIFECYCLE_STATE_KEY in values:
        lines.append(f'converter: lifecycle state {values[names.LIFECYCLE_STATE_KEY]}')
    return lines


def format_diagnostics(status: DiagnosticStatus, seconds: float, settings: bool = True
                       ) -> List[str]:
    """Return the lines of a conversion status, with its settings when ``settings``."""
    lines = status_lines(status, seconds)
    if settings:
        values = {kv.key: kv.value for kv in status.values}
        for line in settings_lines(values):
            lines.extend(indented(line, seconds))
    return lines


def indented(text: str, seconds: float) -> List[str]:
    """Return ``text`` as the continuation of a line that starts with the time ``seconds``."""
    indent = len(relative_time(seconds)) + 2
    return fit(' ' * indent + text, indent=indent)


def status_names(converter: str, input_name: str = '') -> Tuple[str, ...]:
    """
    Return the names the conversion status of ``converter`` may have on ``/diagnostics``.

    ``converter`` is the fully qualified node name (``/rot_convert``); the status is
    ``'/rot_convert: conversion'``, or ``'rot_convert: conversion'`` from converters that
    name it by their bare node name. Input N of a converter with several has
    ``'/rot_convert: N conversion'``.
    """
    full = '/' + converter.strip('/')
    if input_name not in ('', '*'):
        return (names.status_name(full, names.CONVERSION, input_name),)
    return (names.status_name(full, names.CONVERSION),
            names.status_name(full.rsplit('/', 1)[-1], names.CONVERSION))


def converter_of(status_name: str) -> Optional[str]:
    """
    Return the converter a ``'<name>: conversion'`` status is of, or None.

    The status of input N of a converter with several, ``'<name>: N conversion'``, is of
    ``<name>`` too.
    """
    parsed = names.parse_status_name(status_name)
    return parsed.node if parsed is not None and parsed.kind == names.CONVERSION else None


def missing_line(converter: str, seconds: float, others: List[str]) -> str:
    """
    Return the one line that says nothing came from ``converter`` for ``seconds`` seconds.

    It names the converters whose status is on ``/diagnostics`` (``others``), as many as
    fit in 100 columns, and how many more there are.
    """
    head = f'monitor: no {converter} for {number(seconds, "g")} s; '
    if not others:
        return fit(head + 'no converter status on /diagnostics')[0]
    head += 'converters on /diagnostics: '
    for shown in range(len(others), 0, -1):
        more = len(others) - shown
        line = head + ', '.join(others[:shown]) + (f' (+{more} more)' if more else '')
        if len(line) <= WIDTH:
            return line
    return fit(f'{head}{others[0]}' + (f' (+{len(others) - 1} more)' if len(others) > 1
                                       else ''))[0]


def input_of_status(converter: str, status_name: str) -> Optional[str]:
    """
    Return the input of ``converter`` a status is of: '' for a converter without inputs.

    ``'/m: conversion'`` (or the bare ``'m: conversion'``) is of the single input '', and
    ``'/m: N conversion'`` of input N; None for any other status (another converter's, the
    summary of several inputs).
    """
    if status_name in status_names(converter):
        return ''
    parsed = names.parse_status_name(status_name)
    if (parsed is not None and parsed.kind == names.CONVERSION and parsed.input_name
            and parsed.node == '/' + converter.strip('/')):
        return parsed.input_name
    return None


def is_summary_of(converter: str, status_name: str) -> bool:
    """Tell whether a status is the node-wide summary of ``converter`` (several inputs)."""
    parsed = names.parse_status_name(status_name)
    return (parsed is not None and parsed.kind == names.SUMMARY
            and parsed.node in ('/' + converter.strip('/'), converter.strip('/')))


def topic_group(base: str, topics: Sequence[str] = OUTPUT_TOPICS) -> str:
    """Return the topics ``<base>/<topic>`` written as one: ``/m/{euler,axis_angle}``."""
    if len(topics) == 1:
        return f'{base}/{topics[0]}'
    return f'{base}/{{{",".join(topics)}}}'


#: The outputs of a pose_array input that monitor does not show.
ARRAY_TOPICS = tuple(o.topic for o in outputs_of('pose_array') if o.topic != SINGULARITY)


def array_line(converter: str, name: str, base: str) -> List[str]:
    """Return the note that input ``name`` ('' the single one) is a PoseArray: reports only."""
    which = f'input {name} of {converter}' if name else converter
    return fit(f'monitor: {which} converts pose_array: shown are its singularity reports and '
               f'status, not its arrays {topic_group(base, ARRAY_TOPICS)}', indent=9)


def no_such_input_line(converter: str, name: str, inputs: Sequence[str]) -> List[str]:
    """
    Return the note that ``converter`` has no input ``name``, with the inputs it has.

    ``inputs`` are the names on its statuses; '' alone is a converter without ``inputs``.
    """
    if list(inputs) == ['']:
        text = (f'monitor: {converter} has no input {name}: it has a single input, '
                'followed without -p input')
    else:
        names = ', '.join(n for n in inputs if n)
        text = (f'monitor: {converter} has no input {name}; its inputs: {names} '
                '(-p input:=NAME follows one, no input all); waiting for input ' + name)
    return fit(text, indent=9)
