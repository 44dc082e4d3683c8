"""
Input validation shared by the scalar modules: real numbers, sequences of them, messages.

The scalar checks (:func:`~rot_convert.core.quaternion.check_quaternion`,
:func:`~rot_convert.core.euler.check_euler`,
:func:`~rot_convert.core.axis_angle.check_rotation_vector`,
:func:`~rot_convert.core.matrix.check_matrix`) accept and reject elements with these
helpers, and so do the batch path's arrays of objects and the other entry points that take
numbers. A real number is an instance of :class:`numbers.Real` that is not a bool (ints,
floats, numpy integer and floating scalars, fractions) or a 0-d numpy array of integer or
floating dtype (what ``np.squeeze`` and ``a[..., 0]`` return). Strings (numeric or not),
bytes, None, bools (``numpy.bool_`` included), complex numbers, 0-d arrays of any other dtype
(bool, complex, str, object) and nested sequences are not: they are a ``'shape'`` error.
The element types are checked before the values, so an input with an element of the wrong
type is a ``'shape'`` error even if another element is NaN.
"""

from math import isfinite
from numbers import Real

from rot_convert.core.errors import RotationError

__all__ = [
    'NOT_SEQUENCES', 'any_floats', 'describe', 'floats', 'is_real', 'is_real_type',
    'length_error', 'real', 'reals', 'type_name',
]

#: Containers that are never a sequence of numbers, though iterable.
NOT_SEQUENCES = (str, bytes, dict, set, frozenset)


def describe(value, depth: int = 0) -> str:
    """Return a short readable rendering of a (possibly nested) input value."""
    if value is None or isinstance(value, (bool, str, bytes, int)):
        return repr(value)
    if isinstance(value, Real):
        try:
            return repr(float(value))
        except (TypeError, ValueError, OverflowError):
            return repr(value)
    if depth < 2 and not isinstance(value, (dict, set, frozenset)):
        try:
            items = tuple(value)
        except TypeError:
            items = None
        if items is not None and len(items) <= 12:
            inner = ', '.join(describe(item, depth + 1) for item in items)
            return f'({inner},)' if len(items) == 1 else f'({inner})'
    text = repr(value)
    return text if len(text) <= 120 else text[:117] + '...'


def type_name(value) -> str:
    """Name the type of a value for an error message."""
    return 'None' if value is None else type(value).__name__


def is_real_type(kind: type) -> bool:
    """
    Return True for a type all of whose instances are accepted: a :class:`numbers.Real`.

    Bools are not; neither is ``numpy.ndarray``, whose 0-d instances are accepted or not by
    their dtype: check values of another type one by one with :func:`is_real`.
    """
    return issubclass(kind, Real) and not issubclass(kind, bool)


def _is_real_array(value) -> bool:
    """Return True for a 0-d array of integer or floating dtype (numpy is never imported)."""
    try:
        return value.ndim == 0 and value.dtype.kind in 'iuf' and value.shape == ()
    except AttributeError:
        return False


def is_real(value) -> bool:
    """Return True for an accepted element (see the module docstring)."""
    return value.__class__ is float or is_real_type(type(value)) or _is_real_array(value)


def _type_error(value, form: str, whole) -> RotationError:
    """Return the 'shape' error of an element that is not a real number."""
    return RotationError(
        f'expected {form}, got {describe(whole)}: '
        f'element {describe(value)} is {type_name(value)}, not a real number', 'shape')


def real(value, form: str, whole) -> float:
    """
    Convert one element to float, or raise RotationError 'shape' / 'non_finite'.

    See the module docstring for what counts as a real number.
    """
    if not is_real(value):
        raise _type_error(value, form, whole)
    try:
        result = float(value)
    except (TypeError, ValueError, OverflowError):
        raise RotationError(
            f'expected {form}, got {describe(whole)}: '
            f'element {describe(value)} is not convertible to float', 'shape') from None
    if not isfinite(result):
        raise RotationError(f'expected {form}, got {describe(whole)}', 'non_finite')
    return result


def length_error(value, form: str, count: int) -> RotationError:
    """Build the 'shape' error of a value that is not a sequence of ``count`` numbers."""
    if value is None:
        got = 'None'
    elif isinstance(value, NOT_SEQUENCES):
        got = f'{type_name(value)} {describe(value)}'
    else:
        try:
            n = len(value)
        except TypeError:
            got = f'{type_name(value)} {describe(value)}'
        else:
            got = f'{n} values {describe(value)}'
    return RotationError(f'expected {form}, got {got}', 'shape')


def floats(items, form: str, whole) -> tuple:
    """
    Convert elements to a tuple of finite floats: 'shape' first, then 'non_finite'.

    Every element's type is checked before any value, so the reason does not depend on the
    order of the elements (and is the batch path's, which rejects a whole array of a wrong
    element type before it looks at any value).
    """
    for item in items:
        if not is_real(item):
            raise _type_error(item, form, whole)
    return tuple([real(item, form, whole) for item in items])


def any_floats(items, form: str, whole) -> tuple:
    """
    Convert real numbers to a tuple of floats, NaN and infinities included, or raise 'shape'.

    For the inputs that a non-finite value does not make invalid (a previous quaternion,
    whose NaN dot keeps the sign).
    """
    for item in items:
        if not is_real(item):
            raise _type_error(item, form, whole)
    try:
        return tuple([float(item) for item in items])
    except (TypeError, ValueError, OverflowError):
        raise RotationError(
            f'expected {form}, got {describe(whole)}: not convertible to float', 'shape') from None


def reals(value, count: int, form: str, finite: bool = True) -> tuple:
    """
    Convert a sequence of exactly ``count`` real numbers to a tuple of floats.

    With ``finite`` (the default) NaN or an infinity is a ``'non_finite'`` error.
    """
    if isinstance(value, NOT_SEQUENCES):
        raise length_error(value, form, count)
    try:
        items = tuple(value)
    except TypeError:
        raise length_error(value, form, count) from None
    if len(items) != count:
        raise length_error(value, form, count)
    return floats(items, form, value) if finite else any_floats(items, form, value)
