#!/usr/bin/env python3
"""
Count the machine instructions of one message, load-independent: pipeline, node, relay.

Not a test. Runs ``--count`` QuaternionStamped messages (prepared bytes, the three default
outputs, default settings) under ``valgrind --tool=callgrind``, once with ``--count 0`` and
once with the count given, and prints the instructions per message of the main thread: the
difference of the two totals divided by the count, so the interpreter's start-up and the
imports cancel (the middleware's own threads, which run by the clock, are left out).
Instruction counts do not depend on the machine's load, so a before/after comparison holds
on a busy machine. ``--what``:

* ``pipeline``: :meth:`SinglePipeline.process`, bytes in, the outputs' bytes out;
* ``node``: a converter node (private context, not spun) and its input's ``on_raw``, the
  callback its executor calls with each message: the pipeline and three ``publish_raw``
  (no subscriber, so no transport);
* ``relay``: the raw 3-output relay's callback (``bench/relay.py --mode raw3``) on three
  publishers of a plain node, the same way: the node's figure against it is the callbacks'
  ratio, without the executor and the transport both share.

Usage, from the repository root::

    .venv/bin/python bench/callgrind_message.py [--what pipeline] [--count 20000] [--frames]

``--frames`` converts NED/FRD input mounted at (0, 0, 90) degrees instead (``pipeline``).
With ``ROT_CONVERT_ROOT`` naming another source tree (an export of an older commit), that
tree's package is counted (``node`` also in a tree whose node is one module, converter.py
at the package's top, from before the package had rooms). ``--inner`` runs the
messages without valgrind (what valgrind runs).
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile
from types import SimpleNamespace
from typing import Any, List, Optional

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.environ.get('ROT_CONVERT_ROOT') or os.path.dirname(HERE)

#: A generic orientation, away from every singularity of the default sequence (x, y, z, w).
Q = (0.1825741858350554, 0.3651483716701107, 0.5477225575051661, 0.7302967433402214)


def message() -> bytes:
    """Return a serialized QuaternionStamped of ``Q``, frame ``imu_link``, built by hand."""
    import struct
    frame = b'imu_link\x00'
    head = b'\x00\x01\x00\x00' + struct.pack('<iII', 12, 34, len(frame)) + frame
    return head + b'\x00' * (-(len(head) - 4) % 8) + struct.pack('<4d', *Q)


def callback(what: str) -> Any:
    """Return the node's or the relay's callback of one message (bytes), in a new context."""
    import rclpy
    from rclpy.node import Node
    context = rclpy.Context()
    rclpy.init(context=context)
    if what == 'relay':
        from geometry_msgs.msg import QuaternionStamped
        from geometry_msgs.msg import Vector3Stamped
        sys.path.insert(0, HERE)
        from relay import raw3_callback
        node = Node('bench_relay', context=context)
        return raw3_callback(*(node.create_publisher(t, name, 10) for t, name in (
            (QuaternionStamped, '~/quaternion'), (Vector3Stamped, '~/euler'),
            (Vector3Stamped, '~/axis_angle'))))
    if not os.path.isdir(os.path.join(ROOT, 'rot_convert', 'node')):
        # A tree from before the package had rooms: the node is one module, one input.
        from rot_convert.converter import ConverterNode as OneInputNode
        return OneInputNode(context=context).on_raw
    from rot_convert.node.converter import ConverterNode
    return ConverterNode(context=context).channel().on_raw


def inner(count: int, frames: bool, what: str = 'pipeline') -> None:
    """Run ``count`` messages through ``what`` (what valgrind measures)."""
    sys.path.insert(0, ROOT)
    if what != 'pipeline':
        call = callback(what)
        data = message()
        call(data)
        for _ in range(count):
            call(data)
        return
    from rot_convert.core.stream import StreamOptions
    from rot_convert.pipeline.single import SinglePipeline
    correction = None
    if frames:
        from rot_convert.core.frames import frame_correction
        correction = frame_correction('ned', 'frd', (0.0, 0.0, 90.0))
    settings = SimpleNamespace(stream=StreamOptions(frames=correction),
                               outputs=frozenset(('quaternion', 'euler', 'axis_angle')))
    targets = {name: name for name in ('quaternion', 'euler', 'axis_angle', 'matrix',
                                       'imu', 'singularity')}
    pipeline = SinglePipeline('quaternion', targets, 'bench: singularity', lambda d: d)
    data = message()

    def no_header() -> bytes:
        return b''
    assert len(pipeline.process(data, settings, no_header)) == 3
    process = pipeline.process
    for _ in range(count):
        process(data, settings, no_header)


def instructions(count: int, frames: bool, what: str) -> int:
    """Return the total instructions of one valgrind run of ``count`` messages."""
    sys.path.insert(0, HERE)
    import common
    domain, lock = common.lock_domain()
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, 'callgrind.out')
        argv = ['valgrind', '--tool=callgrind', '--separate-threads=yes',
                f'--callgrind-out-file={out}',
                sys.executable, os.path.abspath(__file__), '--inner', '--count', str(count),
                '--what', what]
        if frames:
            argv.append('--frames')
        try:
            subprocess.run(argv, check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, env=common.child_env(domain))
        finally:
            lock.release()
        # The main thread only: the middleware's threads run by the clock, not per message.
        with open(out + '-01', encoding='utf-8') as stream:
            text = stream.read()
    found = re.search(r'^(?:summary|totals): (\d+)', text, re.MULTILINE)
    if found is None:
        raise RuntimeError('no totals in the callgrind output')
    return int(found.group(1))


def main(argv: Optional[List[str]] = None) -> int:
    """Print the instructions per message of the pipeline."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--count', type=int, default=20000)
    parser.add_argument('--frames', action='store_true')
    parser.add_argument('--what', choices=('pipeline', 'node', 'relay'), default='pipeline')
    parser.add_argument('--inner', action='store_true')
    args = parser.parse_args(argv)
    if args.inner:
        inner(args.count, args.frames, args.what)
        return 0
    base = instructions(0, args.frames, args.what)
    total = instructions(args.count, args.frames, args.what)
    print('%s of %s: %.0f instructions per message (%d messages, callgrind)' % (
        args.what, ROOT, (total - base) / args.count, args.count))
    return 0


if __name__ == '__main__':
    sys.exit(main())
