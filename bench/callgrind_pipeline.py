#!/usr/bin/env python3
"""
Count the machine instructions of one message through the pipeline, load-independent.

Not a test. Runs ``--count`` QuaternionStamped messages (prepared bytes, the three default
outputs, default settings) through :meth:`SinglePipeline.process` as the node's ``on_raw``
does, under ``valgrind --tool=callgrind``, once with ``--count 0`` and once with the count
given, and prints the instructions per message: the difference of the two totals divided by
the count, so the interpreter's start-up and the imports cancel. Instruction counts do not
depend on the machine's load, so a before/after comparison holds on a busy machine.

Usage, from the repository root::

    .venv/bin/python bench/callgrind_pipeline.py [--count 20000] [--frames]

``--frames`` converts NED/FRD input mounted at (0, 0, 90) degrees instead. With
``ROT_CONVERT_ROOT`` naming another source tree (an export of an older commit), that tree's
pipeline is counted. ``--inner`` runs the messages without valgrind (what valgrind runs).
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile
from types import SimpleNamespace
from typing import List, Optional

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


def inner(count: int, frames: bool) -> None:
    """Run ``count`` messages through the pipeline (what valgrind measures)."""
    sys.path.insert(0, ROOT)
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


def instructions(count: int, frames: bool) -> int:
    """Return the total instructions of one valgrind run of ``count`` messages."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, 'callgrind.out')
        argv = ['valgrind', '--tool=callgrind', f'--callgrind-out-file={out}',
                sys.executable, os.path.abspath(__file__), '--inner', '--count', str(count)]
        if frames:
            argv.append('--frames')
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(out, encoding='utf-8') as stream:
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
    parser.add_argument('--inner', action='store_true')
    args = parser.parse_args(argv)
    if args.inner:
        inner(args.count, args.frames)
        return 0
    base = instructions(0, args.frames)
    total = instructions(args.count, args.frames)
    print('pipeline of %s: %.0f instructions per message (%d messages, callgrind)' % (
        ROOT, (total - base) / args.count, args.count))
    return 0


if __name__ == '__main__':
    sys.exit(main())
