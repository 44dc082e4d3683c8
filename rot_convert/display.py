"""
Text for a person: numbers without ``-0``, times relative to a start, lines that fit.

ROS-free; used by ``monitor``, ``run_demo`` and the ``rot-convert`` table. Only text meant to
be read is shaped here: JSON output keeps its numbers (see :func:`no_negative_zero`).
"""

import math
import textwrap
from typing import Any, List

#: Columns every line of ``make run`` and ``monitor`` fits in.
WIDTH = 100


def number(value: float, spec: str) -> str:
    """
    Format ``value`` with the format ``spec``, never as a negative zero.

    A value that rounds to zero in ``spec`` (``-0.0``, or ``-0.001`` with ``.2f``) is written
    as zero without a sign; NaN and infinities are written as Python writes them.
    """
    text = format(value, spec)
    if math.isfinite(value) and value <= 0.0 and '-' in text:
        try:
            rounded = float(text)
        except ValueError:
            return text
        if rounded == 0.0:
            return format(0.0, spec)
    return text


def no_negative_zero(data: Any) -> Any:
    """
    Return ``data`` (nested dicts, lists, tuples, floats) with every ``-0.0`` made ``0.0``.

    ``x + 0.0`` is ``x`` for every float except ``-0.0``, so no value changes; only the
    sign of a zero, which means nothing for a rotation, is dropped.
    """
    if isinstance(data, float):
        return data + 0.0
    if isinstance(data, dict):
        return {key: no_negative_zero(value) for key, value in data.items()}
    if isinstance(data, list):
        return [no_negative_zero(value) for value in data]
    if isinstance(data, tuple):
        return tuple(no_negative_zero(value) for value in data)
    return data


def relative_time(seconds: float) -> str:
    """Return ``t=+12.350 s``: seconds since a start, with their sign, to the millisecond."""
    if not math.isfinite(seconds):
        return f't={seconds} s'
    text = number(seconds, '.3f')
    return f't={"" if text.startswith("-") else "+"}{text} s'


def fit(text: str, width: int = WIDTH, indent: int = 4) -> List[str]:
    """
    Split ``text`` into lines of at most ``width`` columns.

    Each line of ``text`` is wrapped at spaces (a word longer than a line is cut); the
    continuation lines start with ``indent`` spaces.
    """
    lines: List[str] = []
    for line in text.split('\n'):
        line = line.rstrip()
        if len(line) <= width:
            lines.append(line)
            continue
        lead = len(line) - len(line.lstrip(' '))
        lines.extend(textwrap.wrap(
            line, width=width, initial_indent='', subsequent_indent=' ' * max(lead, indent),
            break_long_words=True, break_on_hyphens=False, drop_whitespace=True,
            replace_whitespace=False) or [''])
    return lines
