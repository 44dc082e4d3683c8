"""
A small equivalent of ``diagnostic_updater`` (REP 107), which is not on PyPI.

* :class:`Updater` owns a timer and the ``/diagnostics`` publisher; every period it asks
  each registered task to fill a :class:`TaskStatus` and publishes them in one
  DiagnosticArray.
* :class:`RateMeter` measures an event rate over a window of periods with the node clock;
  it reports no rate (never a division by zero) while time stands still, as it does under
  ``use_sim_time`` with a paused clock.
* :class:`ConversionCounters` holds the counts the ``converter`` node reports: the
  pipeline's :class:`rot_convert.pipeline.counts.Counts`, the node's QoS events and the
  input it dropped unconverted, by reason (:data:`DROP_REASONS`).
"""

from collections import deque
from typing import Callable, Dict, List, Optional

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from rclpy.clock import Clock
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rot_convert.core.report import Level
from rot_convert.node.messages import LEVEL_BYTES
from rot_convert.pipeline.counts import Counts

#: The reason of input that arrives while the node is not active (its lifecycle state).
INACTIVE = 'inactive'

#: Every reason the node drops a message for before the pipeline sees it, in order.
DROP_REASONS = (INACTIVE,)


class TaskStatus:
    """
    A status being filled by a task: level, summary message and key/values.

    Levels are kept as ints internally (0 OK, 1 WARN, 2 ERROR, 3 STALE) and written as
    the DiagnosticStatus bytes.
    """

    __slots__ = ('name', 'hardware_id', 'level', 'message', 'values')

    def __init__(self, name: str, hardware_id: str = '') -> None:
        self.name = name
        self.hardware_id = hardware_id
        self.level = 0
        self.message = ''
        self.values: List[KeyValue] = []

    def summary(self, level: int, message: str) -> None:
        """Set the level and the summary message."""
        self.level = int(level)
        self.message = message

    def add(self, key: str, value: object) -> None:
        """Append one key/value; the value is written with ``str``."""
        self.values.append(KeyValue(key=key, value=str(value)))

    def to_msg(self) -> DiagnosticStatus:
        """Return the DiagnosticStatus message."""
        return DiagnosticStatus(
            level=LEVEL_BYTES[self.level], name=self.name, message=self.message,
            hardware_id=self.hardware_id, values=self.values)


class Updater:
    """
    Publish the statuses of registered tasks on ``/diagnostics`` every ``period`` seconds.

    The timer runs on the node clock, so it follows ``use_sim_time`` like the C++ and
    Python ``diagnostic_updater``.
    """

    def __init__(self, node: Node, period: float, hardware_id: str = '') -> None:
        self._node = node
        self._hardware_id = hardware_id
        self._tasks: List[tuple] = []
        self._publisher = node.create_publisher(
            DiagnosticArray, '/diagnostics', QoSProfile(depth=10))
        self._period = period
        self._timer = node.create_timer(period, self.update)

    @property
    def period(self) -> float:
        """Return the publishing period in seconds."""
        return self._period

    def add(self, name: str, task: Callable[[TaskStatus], None],
            hardware_id: Optional[str] = None) -> None:
        """
        Register a task that fills the status called ``name`` each period.

        ``hardware_id`` is the status's own (an input topic of a converter with several);
        None takes the updater's.
        """
        self._tasks.append((name, task, self._hardware_id if hardware_id is None
                            else hardware_id))

    def set_period(self, period: float) -> None:
        """
        Change the publishing period; the next update comes one new period from now.

        The timer is kept and re-timed, not re-created: a parameter change then changes no
        entity of the node under its executor.
        """
        if period == self._period:
            return
        self._period = period
        self._timer.timer_period_ns = int(round(period * 1e9))
        self._timer.reset()

    def update(self) -> None:
        """Run every task and publish their statuses now."""
        array = DiagnosticArray()
        array.header.stamp = self._node.get_clock().now().to_msg()
        for name, task, hardware_id in self._tasks:
            status = TaskStatus(name, hardware_id)
            task(status)
            array.status.append(status.to_msg())
        self._publisher.publish(array)

    def destroy(self) -> None:
        """Destroy the timer and the publisher."""
        self._node.destroy_timer(self._timer)
        self._node.destroy_publisher(self._publisher)


class RateMeter:
    """
    Rate of a growing count over the last ``window`` samples, on a given clock.

    Call :meth:`sample` once per period with the cumulative count. The rate is None until
    two samples lie at different times, so a clock that stands still never divides by zero;
    a clock that jumps back (a restarted simulation) restarts the window.
    """

    def __init__(self, clock: Clock, window: int = 5) -> None:
        self._clock = clock
        self._samples: deque = deque(maxlen=window + 1)

    def sample(self, count: int) -> Optional[float]:
        """Record ``count`` now and return the events per second over the window, or None."""
        now = self._clock.now().nanoseconds
        if self._samples and now < self._samples[-1][0]:
            self._samples.clear()
        self._samples.append((now, count))
        t0, c0 = self._samples[0]
        dt = (now - t0) * 1e-9
        if dt <= 0.0:
            return None
        return (count - c0) / dt


class ConversionCounters(Counts):
    """
    Counts of the ``converter`` node since start, and the worst level of the period.

    The pipeline's counts (:class:`rot_convert.pipeline.counts.Counts`: ``rejected`` has one
    key per reason) and the node's own: ``qos_incompatible`` and ``lost``, the input
    messages that the middleware reported lost (the ``message_lost`` event); a period with
    losses is WARN; ``dropped``, by reason, the messages it took and did not convert
    (neither received nor rejected: not an error).
    """

    __slots__ = ('qos_incompatible', 'lost', 'dropped')

    def __init__(self) -> None:
        super().__init__()
        self.qos_incompatible = 0
        self.lost = 0
        self.dropped: Dict[str, int] = dict.fromkeys(DROP_REASONS, 0)

    def drop(self, reason: str) -> None:
        """Count one message dropped unconverted for ``reason``."""
        self.dropped[reason] += 1

    def qos_event(self) -> None:
        """Count one incompatible-QoS event."""
        self.qos_incompatible += 1
        if self.worst < Level.WARN:
            self.worst = int(Level.WARN)
        self._event('incompatible QoS')

    def lost_event(self, count: int) -> None:
        """Count ``count`` input messages that the middleware reported lost."""
        if count <= 0:
            return
        self.lost += count
        if self.worst < Level.WARN:
            self.worst = int(Level.WARN)
        self.period_events['input messages lost'] = (
            self.period_events.get('input messages lost', 0) + count)

    def fill(self, status: TaskStatus, rate: Optional[float]) -> None:
        """Write the summary of the period and every count into ``status``."""
        worst, events = self.end_period()
        if events:
            message = ', '.join(f'{what}: {n}' for what, n in events.items())
        elif self.received == 0:
            message = 'waiting for input'
        elif rate == 0.0:
            message = 'no input in the last periods'
        else:
            message = 'converting'
        status.summary(worst, message)
        status.add('received', self.received)
        status.add('converted', self.converted)
        status.add('rejected', sum(self.rejected.values()))
        for reason, n in self.rejected.items():
            status.add(f'rejected {reason}', n)
        status.add('skipped (imu without orientation)', self.skipped_no_orientation)
        status.add('normalised', self.normalised)
        status.add('projected', self.projected)
        status.add('near gimbal lock', self.near_gimbal_lock)
        status.add('at gimbal lock', self.at_gimbal_lock)
        status.add('axis-angle near 0', self.near_zero)
        status.add('axis-angle near pi', self.near_pi)
        status.add('euler covariance skipped (no usable covariance)', self.no_euler_covariance)
        status.add('euler rate skipped (no angular velocity)', self.no_euler_rate)
        status.add('euler uncertainty skipped (near gimbal lock)', self.euler_withheld_near_lock)
        status.add('incompatible QoS events', self.qos_incompatible)
        status.add('input rate (Hz)', 'unknown' if rate is None else f'{rate:.3f}')
        status.add('input messages lost', self.lost)
        for reason, n in self.dropped.items():
            status.add(f'dropped {reason}', n)
