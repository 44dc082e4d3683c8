"""
The counts of a conversion: what happened to each orientation, and the worst of a period.

One :class:`Counts` serves the ``converter`` node (its ``/diagnostics``, through
:class:`rot_convert.node.diagnostics.ConversionCounters`) and ``rot-convert bag`` (its summary),
so the two count the same things the same way. It is updated per message with a few
integer increments.
"""

from typing import Any, Dict

from rot_convert.core.errors import MALFORMED
from rot_convert.core.errors import REASONS
from rot_convert.core.report import Level
from rot_convert.core.report import SingularityReport

#: Reasons the pipeline itself rejects a message for, before the core sees it.
PIPELINE_REASONS = (
    'too_large',        # a PoseArray of more than max_batch_size poses
)

#: Every reason a count can be kept for, in the order they are reported.
ALL_REASONS = REASONS + PIPELINE_REASONS


class Counts:
    """
    Counts since start, and the worst level and the events since :meth:`end_period`.

    ``received``: orientations given to the pipeline (one per single message, malformed or
    not; N per PoseArray); ``messages``: messages of a recorded topic (the bag counts them).
    ``rejected`` has one key per :data:`ALL_REASONS` entry. ``near_gimbal_lock`` includes
    those ``at_gimbal_lock``. The Euler uncertainty outputs (``euler_covariance``,
    ``euler_stddev``, ``euler_rate``) of a converted message are left out, and counted, when
    its orientation covariance is not usable (``no_euler_covariance``: REP 145 "not present"
    or "unknown", or not a covariance), its angular velocity is flagged absent
    (``no_euler_rate``), or it is near gimbal lock (``euler_withheld_near_lock``, once per
    message).
    """

    __slots__ = ('messages', 'received', 'converted', 'skipped_no_orientation', 'rejected',
                 'normalised', 'projected', 'near_gimbal_lock', 'at_gimbal_lock',
                 'near_zero', 'near_pi', 'no_euler_covariance', 'no_euler_rate',
                 'euler_withheld_near_lock', 'worst', 'period_events')

    #: The counts :meth:`add` sums.
    SUMMED = ('converted', 'skipped_no_orientation', 'normalised', 'projected',
              'near_gimbal_lock', 'at_gimbal_lock', 'near_zero', 'near_pi',
              'no_euler_covariance', 'no_euler_rate', 'euler_withheld_near_lock')

    def __init__(self) -> None:
        self.messages = 0
        self.received = 0
        self.converted = 0
        self.skipped_no_orientation = 0
        self.rejected: Dict[str, int] = dict.fromkeys(ALL_REASONS, 0)
        self.normalised = 0
        self.projected = 0
        self.near_gimbal_lock = 0
        self.at_gimbal_lock = 0
        self.near_zero = 0
        self.near_pi = 0
        self.no_euler_covariance = 0
        self.no_euler_rate = 0
        self.euler_withheld_near_lock = 0
        self.worst = 0
        self.period_events: Dict[str, int] = {}

    def record(self, report: SingularityReport) -> None:
        """Count one converted orientation and what its report says."""
        self.converted += 1
        if not report.messages:
            return
        if report.level > self.worst:
            self.worst = int(report.level)
        if report.near_gimbal_lock:
            self.near_gimbal_lock += 1
            self._event('at gimbal lock' if report.at_gimbal_lock else 'near gimbal lock')
            if report.at_gimbal_lock:
                self.at_gimbal_lock += 1
        if report.near_zero:
            self.near_zero += 1
        if report.near_pi:
            self.near_pi += 1
            self._event('axis-angle near pi')
        if report.normalised:
            self.normalised += 1
            self._event('quaternion normalised')
        if report.projected:
            self.projected += 1
            self._event('matrix projected')

    def reject(self, reason: str, count: int = 1) -> None:
        """Count ``count`` rejected orientations (or one malformed message)."""
        self.rejected[reason] = self.rejected.get(reason, 0) + count
        self.worst = int(Level.ERROR)
        self._event(f'rejected ({reason})')

    def _event(self, what: str) -> None:
        self.period_events[what] = self.period_events.get(what, 0) + 1

    def end_period(self) -> tuple:
        """Return (worst level, events of the period) and start a new period."""
        worst, events = self.worst, self.period_events
        self.worst = 0
        self.period_events = {}
        return worst, events

    def add(self, other: 'Counts') -> None:
        """Add the counts of ``other`` (a child frame of a TFMessage) to these."""
        for name in self.SUMMED:
            setattr(self, name, getattr(self, name) + getattr(other, name))
        for reason, count in other.rejected.items():
            self.rejected[reason] = self.rejected.get(reason, 0) + count

    @property
    def rejected_total(self) -> int:
        """Return the number of rejected orientations and malformed messages."""
        return sum(self.rejected.values())

    def as_dict(self) -> Dict[str, Any]:
        """Return the counts of the bag's summary; ``rejected`` by reason, only those seen."""
        order = [r for r in ALL_REASONS if self.rejected.get(r)]
        order += sorted(r for r, n in self.rejected.items() if n and r not in order)
        orientations = self.converted + sum(
            n for r, n in self.rejected.items() if r != MALFORMED)
        return {
            'messages': self.messages, 'orientations': orientations,
            'converted': self.converted,
            'rejected': {reason: self.rejected[reason] for reason in order},
            'skipped': self.skipped_no_orientation, 'normalised': self.normalised,
            'projected': self.projected, 'near_gimbal_lock': self.near_gimbal_lock,
            'at_gimbal_lock': self.at_gimbal_lock, 'near_zero': self.near_zero,
            'near_pi': self.near_pi,
        }
