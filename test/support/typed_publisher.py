"""
Publish a numbered stream of any input type of the converter at a fixed rate (a test helper).

Message ``i`` holds the rotation :func:`reliability_publisher.quaternion_of` ``(i)`` in the
representation of ``--input-type`` (:func:`support.limits.typed_message`), with ``i`` in
``header.frame_id`` where the type has a header. Usage::

    python typed_publisher.py --input-type euler --topic /soak/input --rate 1000
        --duration 60 [--start 0] [--qos reliable|best_effort] [--keep-all] [--depth N]

It waits (bounded) for a subscriber, prints ``publishing`` and at the end ``sent N``;
SIGINT and SIGTERM end it early, still printing ``sent N``. With ``--keep-all`` a publish
that the reader's acknowledgements hold back is retried (:func:`publish_blocking`), and
before ``sent N`` it prints ``blocked S s`` if any was. With ``--phases R:S,R:S`` it
publishes at rate R for S seconds, phase after phase (``--rate`` and ``--duration`` are
then ignored; rate 0 is a pause), and prints ``phase K sent N in T s, ended at WALL``
after each. ``--stamp-now`` stamps each message with the wall clock instead of its index,
for latency measurements. ``--raw`` (QuaternionStamped only) publishes serialized bytes
built per message from the index and the stamp, with the rotation of message 0 in every
message: about ten times the rate of message objects, for a publisher that has to outrun
the converter.
"""

import argparse
from pathlib import Path
import struct
import sys
import time
from typing import Any, List, Tuple


sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def parse_phases(text: str) -> List[Tuple[float, float]]:
    """Return [(rate, seconds), ...] of a ``R:S,R:S`` string."""
    return [(float(r), float(s)) for r, s in (part.split(':') for part in text.split(','))]


#: Seconds a keep-all publish may stay blocked by a reader that does not acknowledge.
BLOCKED_LIMIT = 30.0


def publish_blocking(publisher: Any, msg: Any) -> float:
    """
    Publish ``msg`` on a keep-all reliable ``publisher``; return the seconds it was blocked.

    A keep-all writer whose history is full of samples a reader has not acknowledged blocks
    the publish for rmw's max_blocking_time, then fails it ("cannot publish data") without
    sending: flow control, which a stream that must lose nothing waits out, up to
    BLOCKED_LIMIT seconds.
    """
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

    started, refused = time.monotonic(), False
    while True:
        try:
            publisher.publish(msg)
            return time.monotonic() - started if refused else 0.0
        except _rclpy.RCLError:
            refused = True
            if time.monotonic() - started > BLOCKED_LIMIT:
                raise


def main() -> int:
    """Run the publisher; return the exit status."""
    parser = argparse.ArgumentParser()
    parser.add_argument('--input-type', default='quaternion')
    parser.add_argument('--topic', required=True)
    parser.add_argument('--rate', type=float, default=1000.0)
    parser.add_argument('--duration', type=float, default=10.0)
    parser.add_argument('--phases', default='')
    parser.add_argument('--start', type=int, default=0, help='index of the first message')
    parser.add_argument('--qos', default='reliable', choices=('reliable', 'best_effort'))
    parser.add_argument('--depth', type=int, default=1000)
    parser.add_argument('--keep-all', action='store_true')
    parser.add_argument('--match-timeout', type=float, default=30.0)
    parser.add_argument('--stamp-now', action='store_true',
                        help='stamp each message with the wall clock (for latency)')
    parser.add_argument('--raw', action='store_true',
                        help='QuaternionStamped as bytes, the rotation of message 0 in each')
    args = parser.parse_args()
    phases = parse_phases(args.phases) if args.phases else [(args.rate, args.duration)]

    import rclpy
    from helper_node import qos
    from helper_node import start_node
    from support.limits import typed_message

    node, stop = start_node('typed_publisher')
    publisher = node.create_publisher(type(typed_message(args.input_type, 0)), args.topic, qos(
        args.depth, args.qos == 'reliable', args.keep_all))
    if args.raw and args.input_type != 'quaternion':
        parser.error('--raw publishes QuaternionStamped (input type quaternion) only')
    if args.raw:
        first = typed_message(args.input_type, 0).quaternion
        body = struct.pack('<4d', first.x, first.y, first.z, first.w)
    head = struct.Struct('<4siII').pack

    def serialized(index: int, sec: int, nanosec: int) -> bytes:
        """Return QuaternionStamped ``index`` as CDR: header, padding, the 4 doubles."""
        text = str(index).encode() + b'\x00'
        end = 16 + len(text)
        return (head(b'\x00\x01\x00\x00', sec, nanosec, len(text)) + text
                + b'\x00' * ((4 - end) & 7) + body)
    sent = 0
    blocked = 0.0
    try:
        deadline = time.monotonic() + args.match_timeout
        while publisher.get_subscription_count() == 0 and not stop:
            if time.monotonic() > deadline:
                print('no subscriber', flush=True)
                return 3
            time.sleep(0.01)
        time.sleep(0.2)   # let the subscriber's side of discovery finish as well
        print('publishing', flush=True)
        for number, (rate, seconds) in enumerate(phases):
            if rate <= 0.0:     # a pause
                time.sleep(seconds)
                print(f'phase {number} sent {sent} in {seconds:.3f} s, ended at '
                      f'{time.time():.3f}', flush=True)
                continue
            period = 1.0 / rate
            total = int(round(rate * seconds))
            start = time.monotonic()
            for k in range(total):
                if stop:
                    break
                delay = start + k * period - time.monotonic()
                if delay > 0.0:
                    time.sleep(delay)
                index = args.start + sent
                if args.raw:
                    sec, nanosec = (divmod(time.time_ns(), 10 ** 9) if args.stamp_now
                                    else (index // 1000, (index % 1000) * 1_000_000))
                    publisher.publish(serialized(index, sec, nanosec))
                    sent += 1
                    continue
                msg = typed_message(args.input_type, index)
                if args.stamp_now:
                    now = time.time_ns()
                    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(now, 10 ** 9)
                if args.keep_all:
                    blocked += publish_blocking(publisher, msg)
                else:
                    publisher.publish(msg)
                sent += 1
            print(f'phase {number} sent {sent} in {time.monotonic() - start:.3f} s, ended at '
                  f'{time.time():.3f}', flush=True)
        time.sleep(0.5)   # let reliable delivery of the tail finish
    finally:
        if blocked:
            print(f'blocked {blocked:.3f} s', flush=True)
        print(f'sent {sent}', flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
