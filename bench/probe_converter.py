"""
Run the installed converter with timers around the steps of its per-message path.

Same command line as the installed ``converter``. ``PROBE`` (environment) chooses what the
raw-path callback does, so that a benchmark rung can tell the node's cost from its callback's:

* ``steps`` (default): the converter's own steps (read, convert, count, write, publish),
  each timed with ``perf_counter_ns`` as it runs after the wake (``cold``); then
  ``handle_bytes`` once more on the same bytes, at once (``hot``, caches warm);
* ``relay``: the raw three-output relay's callback (``bench/relay.py --mode raw3``) in the
  converter node: the node, its executor and its entities, without the conversion.

After ``PROBE_COUNT`` messages (default 9000; the first 500 are left out) it prints one
line per step on stderr: median and 90th percentile in microseconds.
"""

import os
import statistics
import sys
from time import perf_counter_ns
from typing import List, Tuple

from relay import raw3_callback

from rot_convert import cdr
from rot_convert.core.quaternion import quaternion_from_xyzw
from rot_convert.core.quaternion import xyzw_from_quaternion
from rot_convert.core.stream import euler_in_unit
from rot_convert.node.converter import ConverterNode
from rot_convert.node.runtime import spin_node

MODE = os.environ.get('PROBE', 'steps')
COUNT = int(os.environ.get('PROBE_COUNT', '9000'))
STEPS = ('read', 'convert', 'count', 'write', 'publish', 'hot handle_bytes')


class ProbeConverter(ConverterNode):
    """The converter, quaternion input, with its raw-path callback timed or replaced."""

    def __init__(self) -> None:
        super().__init__()
        self._times: List[Tuple[int, ...]] = []
        channel = self.channel()
        self._topics, self._pipeline = channel.topics, channel.pipeline
        self._counters, self._channel = channel.counters, channel
        channel.subscription.callback = self.on_raw
        publishers = self._topics.publishers
        self._relay = raw3_callback(
            publishers['quaternion'], publishers['euler'], publishers['axis_angle'])

    def on_raw(self, data: bytes) -> None:
        """Time the steps (``steps``) or relay the input (``relay``)."""
        if MODE == 'relay':
            self._relay(data)
            return
        t0 = perf_counter_ns()
        reading = self._pipeline._read(data)
        t1 = perf_counter_ns()
        conversion = self._pipeline.stream.convert(
            quaternion_from_xyzw(reading.values), self._channel.settings.stream)
        t2 = perf_counter_ns()
        self._counters.record(conversion.report)
        t3 = perf_counter_ns()
        prefix = cdr.stamped_prefix(reading.header)
        e = euler_in_unit(conversion.euler, self._channel.settings.stream.angle_unit)
        r = conversion.rotation_vector
        publishers = self._topics.publishers
        payloads = (
            (publishers['quaternion'], cdr.quaternion_stamped(
                prefix, xyzw_from_quaternion(conversion.quaternion))),
            (publishers['euler'], cdr.vector3_stamped(prefix, e)),
            (publishers['axis_angle'], cdr.vector3_stamped(prefix, r)))
        t4 = perf_counter_ns()
        for publisher, payload in payloads:
            publisher.handle.publish_raw(payload)
        t5 = perf_counter_ns()
        self.handle_bytes(data)
        t6 = perf_counter_ns()
        self._times.append((t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5))
        if len(self._times) == COUNT:
            kept = self._times[500:]
            for index, step in enumerate(STEPS):
                values = sorted(t[index] for t in kept)
                print('probe %-16s median %6.2f us  p90 %6.2f us' % (
                    step, statistics.median(values) / 1e3,
                    values[int(len(values) * 0.9)] / 1e3), file=sys.stderr, flush=True)


if __name__ == '__main__':
    spin_node(ProbeConverter, sys.argv)
