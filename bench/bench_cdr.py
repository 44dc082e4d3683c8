#!/usr/bin/env python3
"""
Time one message's work on the node's path, with no DDS, beside rclpy's typed serialization.

One QuaternionStamped input (frame_id ``base_link``), converted to the three default outputs
(QuaternionStamped, Vector3Stamped Euler, Vector3Stamped rotation vector): the
:mod:`rot_convert.cdr` read, the conversion (:class:`rot_convert.core.stream.OrientationStream`),
one header prefix and three template writes, which is what the node hands to ``publish_raw``.
The same work through rclpy's ``deserialize_message`` and ``serialize_message`` (the rows
marked typed) is the reference: what a node on message objects would pay.

Each step is also timed alone, so the table says where the time goes. Times are the minimum
over ``--repeat`` runs of ``--number`` calls (timeit), per message.

Usage, from the repository root: ``.venv/bin/python bench/bench_cdr.py``.
"""

import argparse
import os
import sys
import timeit
from typing import Callable, Dict, List, Optional, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from geometry_msgs.msg import QuaternionStamped  # noqa: E402
from geometry_msgs.msg import Vector3Stamped  # noqa: E402
from rclpy.serialization import deserialize_message  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from rot_convert import cdr  # noqa: E402
from rot_convert.core.stream import OrientationStream  # noqa: E402

#: A generic orientation, away from every singularity of the default sequence (x, y, z, w).
Q = (0.1825741858350554, 0.3651483716701107, 0.5477225575051661, 0.7302967433402214)


def make_input() -> bytes:
    """Return the serialized input message."""
    msg = QuaternionStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_000, 123_456_789
    msg.header.frame_id = 'base_link'
    msg.quaternion.x, msg.quaternion.y, msg.quaternion.z, msg.quaternion.w = Q
    return serialize_message(msg)


def cases(data: bytes) -> Dict[str, Callable[[], object]]:
    """Return the timed calls, by label: whole paths and their steps."""
    stream = OrientationStream('quaternion')
    convert = stream.convert
    out_q = QuaternionStamped()
    out_e = Vector3Stamped()
    out_a = Vector3Stamped()
    typed_msg = deserialize_message(data, QuaternionStamped)
    conversion = convert((Q[3], Q[0], Q[1], Q[2]))
    reading = cdr.read_quaternion_stamped(data)
    prefix = cdr.stamped_prefix(reading.header)
    read = cdr.read_quaternion_stamped
    stamped_prefix = cdr.stamped_prefix
    write_q = cdr.quaternion_stamped
    write_v = cdr.vector3_stamped

    def typed() -> Tuple[bytes, bytes, bytes]:
        msg = deserialize_message(data, QuaternionStamped)
        o = msg.quaternion
        c = convert((o.w, o.x, o.y, o.z))
        header = msg.header
        q = c.quaternion
        out_q.header = header
        oq = out_q.quaternion
        oq.x, oq.y, oq.z, oq.w = q[1], q[2], q[3], q[0]
        out_e.header = header
        v = out_e.vector
        v.x, v.y, v.z = c.euler
        out_a.header = header
        v = out_a.vector
        v.x, v.y, v.z = c.rotation_vector
        return serialize_message(out_q), serialize_message(out_e), serialize_message(out_a)

    def raw() -> Tuple[bytes, bytes, bytes]:
        r = read(data)
        x, y, z, w = r.values
        c = convert((w, x, y, z))
        p = stamped_prefix(r.header)
        q = c.quaternion
        return (write_q(p, (q[1], q[2], q[3], q[0])), write_v(p, c.euler),
                write_v(p, c.rotation_vector))

    def typed_refill_three() -> None:
        header = typed_msg.header
        q = conversion.quaternion
        out_q.header = header
        oq = out_q.quaternion
        oq.x, oq.y, oq.z, oq.w = q[1], q[2], q[3], q[0]
        out_e.header = header
        v = out_e.vector
        v.x, v.y, v.z = conversion.euler
        out_a.header = header
        v = out_a.vector
        v.x, v.y, v.z = conversion.rotation_vector

    def typed_serialize_three() -> None:
        serialize_message(out_q)
        serialize_message(out_e)
        serialize_message(out_a)

    def raw_write_three() -> None:
        p = stamped_prefix(reading.header)
        q = conversion.quaternion
        write_q(p, (q[1], q[2], q[3], q[0]))
        write_v(p, conversion.euler)
        write_v(p, conversion.rotation_vector)

    typed()     # fill the output messages once
    assert raw() == tuple(
        cdr.stamped_prefix(reading.header) + serialize_message(m)[len(prefix):]
        for m in (out_q, out_e, out_a))
    return {
        'typed: whole path': typed,
        'raw: whole path': raw,
        'typed: deserialize_message': lambda: deserialize_message(data, QuaternionStamped),
        'raw: cdr.read_quaternion_stamped': lambda: read(data),
        'typed: take x, y, z, w from the message': lambda: (
            typed_msg.quaternion.w, typed_msg.quaternion.x, typed_msg.quaternion.y,
            typed_msg.quaternion.z),
        'both: OrientationStream.convert': lambda: convert((Q[3], Q[0], Q[1], Q[2])),
        'typed: refill the 3 output messages': typed_refill_three,
        'typed: 3 serialize_message': typed_serialize_three,
        'raw: stamped_prefix + 3 template writes': raw_write_three,
        'raw: one template write': lambda: write_q(prefix, (0.1, 0.2, 0.3, 0.9)),
    }


def main(argv: Optional[List[str]] = None) -> int:
    """Time every case and print a Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--number', type=int, default=20000)
    parser.add_argument('--repeat', type=int, default=7)
    args = parser.parse_args(argv)
    data = make_input()
    timed = {}
    for label, call in cases(data).items():
        best = min(timeit.repeat(call, number=args.number, repeat=args.repeat))
        timed[label] = best / args.number * 1e6
    print('load average %s; %d calls, best of %d' % (
        ' '.join('%.2f' % v for v in os.getloadavg()), args.number, args.repeat))
    print()
    print('| step (one QuaternionStamped in, 3 outputs) | us per message |')
    print('|---|---:|')
    for label, us in timed.items():
        print('| %s | %.2f |' % (label, us))
    print()
    print('raw / typed, whole path: %.2f (%.1f x faster)' % (
        timed['raw: whole path'] / timed['typed: whole path'],
        timed['typed: whole path'] / timed['raw: whole path']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
