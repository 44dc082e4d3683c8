"""
Where ``rot-convert bag`` writes besides the output bag: CSV files and the progress bar.

:class:`CsvSink` is one stream's CSV file (a row per orientation, every digit, no ``-0.0``);
:class:`Progress` the one-line bar on a terminal; :func:`file_name` a topic's file name.
"""

import csv
from pathlib import Path
import time
from typing import Any, Dict, Optional, Sequence, TextIO

from rot_convert.cdr.read import frame_id_of
from rot_convert.cdr.read import stamp_of
from rot_convert.cli.bag import topics
from rot_convert.cli.display import no_negative_zero


def file_name(topic: str, suffix: str) -> str:
    """Return the file name of a topic: ``/`` replaced by ``_``."""
    return topic.replace('/', '_') + suffix


class CsvSink:
    """
    One CSV file of a stream: a header row, then one row per orientation.

    Numbers are written with every digit (``repr``) and a zero never as ``-0.0``, as in the
    ``rot-convert`` table and JSON (:func:`rot_convert.cli.display.no_negative_zero`). When
    the stream writes Euler uncertainty outputs (``topics``), their figures follow the
    orientation's, before ``level``: the covariance (``euler_cov_<i><j>_<unit>2``, row-major),
    the standard deviations (``euler_<k>_<axis>_stddev_<unit>``) and the rates
    (``euler_<k>_<axis>_rate_<unit>_s``), empty where a message gave none.
    """

    def __init__(self, path: Path, sequence: str, degrees: bool, indexed: bool,
                 topics: Sequence[str] = ()) -> None:
        self.path = path
        self._file = open(path, 'w', newline='', encoding='utf-8')
        self._writer = csv.writer(self._file, lineterminator='\n')
        self.indexed = indexed
        unit = 'deg' if degrees else 'rad'
        angles = [f'euler_{k}_{axis.lower()}' for k, axis in enumerate(sequence, 1)]
        euler = [f'{a}_{unit}' for a in angles]
        columns = {'euler_covariance': [f'euler_cov_{i}{j}_{unit}2' for i in range(1, 4)
                                        for j in range(1, 4)],
                   'euler_stddev': [f'{a}_stddev_{unit}' for a in angles],
                   'euler_rate': [f'{a}_rate_{unit}_s' for a in angles]}
        #: The Euler uncertainty outputs tabulated, and how many numbers each has.
        self.extra = tuple((name, len(columns[name])) for name in columns if name in topics)
        self._writer.writerow(
            ['log_time_ns', 'stamp', 'frame_id'] + (['index'] if indexed else [])
            + ['qx', 'qy', 'qz', 'qw'] + euler + ['rx', 'ry', 'rz']
            + [c for name, _ in self.extra for c in columns[name]] + ['level', 'message'])
        self._frames: Dict[bytes, str] = {}

    def row(self, t: int, header: bytes, index: Optional[int], q: Any, euler: Any, rv: Any,
            level: str, message: str, figures: Optional[Dict[str, Any]] = None) -> None:
        """
        Write the row of one orientation; ``q`` is (w, x, y, z), None when rejected.

        ``header``: the serialized Header of the orientation's outputs; ``figures``: the
        Euler uncertainty figures the message published, by output.
        """
        frame = self._frames.get(header[8:])
        if frame is None:
            frame = self._frames[header[8:]] = frame_id_of(header)
        head = [t, topics.stamp_text(*stamp_of(header)), frame]
        if self.indexed:
            head.append(index)
        if q is None:
            numbers = [''] * 10
        else:
            numbers = [repr(v) for v in no_negative_zero(
                [float(v) for v in (q[1], q[2], q[3], q[0], *euler, *rv)])]
        for name, count in self.extra:
            values = (figures or {}).get(name)
            numbers += ([''] * count if values is None
                        else [repr(v) for v in no_negative_zero([float(v) for v in values])])
        self._writer.writerow(head + numbers + [level, message])

    def close(self) -> None:
        """Close the file."""
        self._file.close()


class Progress:
    """A one-line progress bar on a terminal: messages done, rate, time left."""

    def __init__(self, total: int, out: TextIO) -> None:
        self.total = max(total, 1)
        self.out = out
        self.start = time.monotonic()
        self._last = 0.0

    def update(self, done: int, force: bool = False) -> None:
        """Redraw the bar, at most ten times a second."""
        now = time.monotonic()
        if not force and now - self._last < 0.1:
            return
        self._last = now
        elapsed = max(now - self.start, 1e-9)
        rate = done / elapsed
        fraction = min(done / self.total, 1.0)
        left = (self.total - done) / rate if rate > 0 else 0.0
        bar = '#' * int(30 * fraction)
        self.out.write(f'\r[{bar:<30}] {done}/{self.total} messages, {rate:,.0f} msg/s, '
                       f'{int(left) // 60}:{int(left) % 60:02d} left ')
        self.out.flush()

    def finish(self, done: int) -> None:
        """Draw the final state and end the line."""
        self.update(done, force=True)
        self.out.write('\n')
        self.out.flush()
