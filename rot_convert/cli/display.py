"""
Text for a person: numbers without ``-0``, times relative to a start, lines that fit.

ROS-free; used by ``monitor``, ``run_demo`` and the ``rot-convert`` table. Only text meant to
be read is shaped here: JSON output keeps its numbers (see :func:`no_negative_zero`).
"""

import math
import re
from typing import Any, List

#: Columns every line of ``make run`` and ``monitor`` fits in.
WIDTH = 100

#: Seconds beyond which :func:`relative_time` writes an exponent.
TIME_LIMIT = 1e7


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


#: A value printed with 10 significant digits beside others of ``scale`` is rounding noise,
#: and printed as 0, below this fraction of ``scale`` (half a unit of the 10th digit).
TABLE_ZERO = 5e-11


def table_number(value: float, width: int, scale: float = 1.0) -> str:
    """
    Format ``value`` with 10 significant digits in ``width`` columns, for the table.

    A value below :data:`TABLE_ZERO` times ``scale``, the size of the quantity it belongs to
    (1 for quaternions, axes and matrices, pi rad or 180 deg for angles), is the rounding of
    a zero (the yaw ``1.3e-14`` deg of an exact quarter turn through NED) and is written as
    ``0``: the table shows what a reader can trust; ``--json`` keeps every digit.
    """
    if abs(value) < TABLE_ZERO * scale:
        value = 0.0
    return number(value, f'>{width}.10g')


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
    """
    Return ``t=+12.350 s``: seconds since a start, with their sign, to the millisecond.

    Beyond :data:`TIME_LIMIT` seconds either way the time is written with an exponent
    (``t=-1.7975e+09 s``), so a time from another clock never makes a line overflow.
    """
    if not math.isfinite(seconds):
        return f't={seconds} s'
    if abs(seconds) >= TIME_LIMIT:
        return f't={seconds:+.4e} s'
    text = number(seconds, '.3f')
    return f't={"" if text.startswith("-") else "+"}{text} s'


def fixed(value: float, width: int, decimals: int) -> str:
    """
    Return ``value`` right-aligned in ``width`` columns with ``decimals`` decimals.

    A value too large for that (``1e300`` in ``8.2f``) is written with an exponent, with as
    many digits as fit and at least one, so that a column stays a column for any number.
    """
    text = number(value, f'{width}.{decimals}f')
    if len(text) <= width or not math.isfinite(value):
        return text
    for digits in range(max(decimals, 1), -1, -1):
        text = number(value, f'{width}.{digits}e')
        if len(text) <= width:
            break
    return text


#: Where a line may break, best first: after ``;``, after ``,``, after ``:``, at a space
#: outside brackets, at any space. Only single spaces break (runs of spaces align columns).
_BREAKS = (r'(?<=;) (?! )', r'(?<=,) (?! )', r'(?<=:) (?! )', r'(?<! ) (?! )')

_OPEN, _CLOSE = '([{', ')]}'


def _split(text: str, level: int) -> List[str]:
    """Split ``text`` at the break points of ``level``, outside brackets but at the last."""
    outside = level < len(_BREAKS) - 1
    pieces, start, depth, positions = [], 0, 0, []
    for index, char in enumerate(text):
        if char in _OPEN:
            depth += 1
        elif char in _CLOSE:
            depth = max(0, depth - 1)
        positions.append(depth)
    for match in re.finditer(_BREAKS[level], text):
        if outside and positions[match.start()]:
            continue
        pieces.append(text[start:match.start()])
        start = match.end()
    pieces.append(text[start:])
    return pieces


def _pack(text: str, level: int, lines: List[str], width: int, indent: str) -> None:
    """Add ``text`` to ``lines`` (the last one is being filled), breaking at ``level``."""
    for piece in _split(text, level):
        current = lines[-1]
        started = bool(current.strip())
        joined = f'{current} {piece}' if started else current + piece
        if len(joined) <= width:
            lines[-1] = joined
        elif started and len(indent) + len(piece) <= width:
            lines.append(indent + piece)
        elif level + 1 < len(_BREAKS):
            _pack(piece, level + 1, lines, width, indent)
        else:
            # One word longer than a line: cut it, after a / or , where one is in reach
            # (a topic name breaks between its parts, never inside one).
            if started:
                lines.append(indent)
            while piece:
                room = width - len(lines[-1])
                cut = room if len(piece) <= room else (
                    max(piece.rfind('/', 1, room), piece.rfind(',', 1, room)) + 1 or room)
                lines[-1] += piece[:cut]
                piece = piece[cut:]
                if piece:
                    lines.append(indent)


def fit(text: str, width: int = WIDTH, indent: int = 4) -> List[str]:
    """
    Split ``text`` into lines of at most ``width`` columns, between phrases.

    Each line of ``text`` that is too long breaks where the fewest phrases are split: after
    a ``;`` if that is enough, else after a ``,``, then after a ``:``, then at a space outside
    brackets, then at any space; a word longer than a line is cut. The continuation lines
    start with ``indent`` spaces (or as many as the line itself starts with).
    """
    lines: List[str] = []
    for line in text.split('\n'):
        line = line.rstrip()
        if len(line) <= width:
            lines.append(line)
            continue
        body = line.lstrip(' ')
        lead = len(line) - len(body)
        wrapped = [' ' * lead]
        _pack(body, 0, wrapped, width, ' ' * min(max(lead, indent), width // 2))
        lines.extend(part.rstrip() for part in wrapped)
    return lines
