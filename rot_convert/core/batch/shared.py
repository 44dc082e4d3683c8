"""
The helpers of the batch backend that every representation uses.

Turning user values into float64 arrays of N rows (the scalar path's element rules), the
options check, norms without under- or overflow, component columns and stacking, the reason
codes of rejected rows and the error of one bad row (the scalar check's message).
"""

import functools
from typing import Optional

import numpy as np

from rot_convert.core.axis_angle import TINY_SQUARE
from rot_convert.core.errors import REASONS
from rot_convert.core.errors import RotationError
from rot_convert.core.validation import describe
from rot_convert.core.validation import is_real
from rot_convert.core.validation import is_real_type
from rot_convert.core.validation import type_name

ON_ERROR = ('raise', 'mask')

#: Reason codes by index; index 0 means valid.
_REASON_CODES = np.array((None,) + REASONS, dtype=object)
_CODE = {reason: index + 1 for index, reason in enumerate(REASONS)}


def _quiet(function):
    """Run a function with numpy's floating-point warnings off (those rows are handled)."""
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
            return function(*args, **kwargs)
    return wrapper


def _as_rows(values, tail: tuple, what: str) -> np.ndarray:
    """
    Return ``values`` as a float64 array of shape (N,) + tail, or raise 'shape'.

    The elements accepted are the scalar path's (:mod:`rot_convert.core.validation`): a
    numpy array of integer or floating dtype, or (nested sequences, object arrays) elements
    that are real numbers and not bools. A bool, a string (numeric or not), None, a complex
    number or a sequence where a number belongs makes the whole call a 'shape' error, as a
    wrong shape does.
    """
    form = f'an array of shape (N, {", ".join(map(str, tail))}) of {what}'
    array = _as_reals(values, form)
    if array.ndim != 1 + len(tail) or array.shape[1:] != tail:
        raise RotationError(f'expected {form}, got shape {array.shape}', 'shape')
    return array


def _as_reals(values, form: str) -> np.ndarray:
    """Return ``values`` as a float64 array of any shape, or raise 'shape' (see _as_rows)."""
    if isinstance(values, np.ndarray) and values.dtype.kind in 'fiu':
        return np.asarray(values, dtype=np.float64)
    if isinstance(values, np.ndarray) and values.dtype.kind != 'O':
        raise RotationError(
            f'expected {form}, got values that are not numbers: an array of dtype '
            f'{values.dtype}', 'shape')
    return _real_array(values, form)


def _real_array(values, form: str) -> np.ndarray:
    """Convert nested sequences (or an object array) of real numbers to float64, or raise."""
    try:
        objects = np.array(values, dtype=object)
    except (TypeError, ValueError) as error:
        raise RotationError(
            f'expected {form}, got values that are not numbers ({error})', 'shape') from None
    flat = objects.reshape(-1)
    # One Python call per element (type), then one check per distinct type; elements of
    # another type (a 0-d array is accepted by its dtype) are checked one by one.
    odd = {kind for kind in set(map(type, flat)) if not is_real_type(kind)}
    bad = [item for item in flat if type(item) in odd and not is_real(item)] if odd else ()
    if bad:
        item = bad[0]
        raise RotationError(
            f'expected {form}, got values that are not numbers: element {describe(item)} '
            f'is {type_name(item)}, not a real number', 'shape')
    try:
        return flat.astype(np.float64).reshape(objects.shape)
    except (TypeError, ValueError, OverflowError) as error:
        raise RotationError(
            f'expected {form}, got values that are not numbers ({error})', 'shape') from None


def _check_option(value: str, options: tuple, name: str) -> None:
    """Raise RotationError('option') unless ``value`` is one of ``options``."""
    if value not in options:
        raise RotationError(
            f'expected {name} to be one of {", ".join(map(repr, options))}, got {value!r}',
            'option')


def _norm(a: np.ndarray, b: np.ndarray, c: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Return the Euclidean norm of two or three component arrays, without under/overflow.

    A plain sqrt of the sum of squares (fast) is recomputed with hypot only on the rows where
    the squares under- or overflowed.
    """
    square = a * a
    square += b * b
    if c is not None:
        square += c * c
    norm = np.sqrt(square)
    if square.size and square.min() >= TINY_SQUARE and square.max() < np.inf:
        return norm
    bad = ~(square >= TINY_SQUARE) | (square == np.inf)
    if bad.any():
        if c is None:
            norm[bad] = np.hypot(a[bad], b[bad])
        else:
            norm[bad] = np.hypot(np.hypot(a[bad], b[bad]), c[bad])
    return norm


def _components(quaternions: np.ndarray) -> tuple:
    """Return the w, x, y, z columns of an (N, 4) array."""
    return quaternions[:, 0], quaternions[:, 1], quaternions[:, 2], quaternions[:, 3]


def _stack(columns, shape: tuple) -> np.ndarray:
    """Stack component arrays into a new array of ``shape`` (N, ...) in C order."""
    out = np.empty(shape)
    flat = out.reshape(shape[0], len(columns))   # not -1: that fails for N = 0
    for index, column in enumerate(columns):
        flat[:, index] = column
    return out


def _first_bad(codes: np.ndarray) -> int:
    """Return the index of the first non-zero code."""
    return int(np.argmax(codes != 0))


def _raise_row(index: int, message: str, reason: str) -> None:
    """Raise the RotationError of one bad row."""
    raise RotationError(f'row {index}: {message}', reason)


def _scalar_error(check, row, *args) -> RotationError:
    """Return the RotationError that the scalar check raises for one row."""
    try:
        check(row.tolist(), *args)
    except RotationError as error:
        return error
    raise AssertionError(f'the scalar check accepted a row that the batch check rejected: {row}')


def _entries(matrices: np.ndarray) -> list:
    """
    Return the 9 entries of (N, 3, 3) matrices, row major, as 9 new contiguous (N,) arrays.

    Separate arrays rather than one (9, N) block: arrays of a few MB reuse the allocator's
    memory from call to call, where a block above its mmap threshold is mapped (and page
    faulted) afresh each time.
    """
    flat = matrices.reshape(matrices.shape[0], 9)
    return [flat[:, index].copy() for index in range(9)]
