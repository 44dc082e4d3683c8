"""
The 24 Euler sequences: their names, their axes and the plans the conversions follow.

A sequence is three axis letters, no letter twice in a row: 12 Tait-Bryan sequences (three
different axes, e.g. ``'xyz'``) and 12 proper Euler sequences (first axis = third axis,
e.g. ``'zyz'``); all lower case is extrinsic (fixed axes), all upper case intrinsic (moving
axes); ``'rpy'`` is an alias of ``'xyz'``. :func:`parse_sequence` turns a name into its
:class:`EulerSequence` (a dict lookup) and :func:`sequence_plan` into the signed axis
permutation that takes it to the canonical ``'xyz'`` or ``'xyx'`` case, which
:mod:`rot_convert.core.euler` (the conversions, and their conventions in full), the batch
path and the Euler uncertainty functions share. Anything else raises
:class:`~rot_convert.core.errors.RotationError` with reason ``'sequence'``.
"""

from typing import NamedTuple

from rot_convert.core.errors import RotationError

__all__ = ['SEQUENCES', 'SEQUENCE_ALIASES', 'EulerSequence', 'parse_sequence', 'sequence_plan']

_AXES = 'xyz'

#: The 24 canonical sequence names: 12 extrinsic (lower case), then 12 intrinsic (upper case).
SEQUENCES = tuple(
    [a + b + c for a in _AXES for b in _AXES for c in _AXES if a != b and b != c and a != c]
    + [a + b + a for a in _AXES for b in _AXES if a != b]
)
SEQUENCES = SEQUENCES + tuple(name.upper() for name in SEQUENCES)

#: Alternative names accepted wherever a sequence is.
SEQUENCE_ALIASES = {'rpy': 'xyz'}

_VALID_FORMS = (
    'expected an Euler sequence: 3 axes from x, y, z, no axis twice in a row, all lower case '
    '(extrinsic, fixed axes) or all upper case (intrinsic, moving axes); one of '
    + ', '.join(SEQUENCES) + ", or the alias 'rpy' (= 'xyz')")


class EulerSequence(NamedTuple):
    """
    A parsed Euler sequence.

    ``axes`` are the axis indices (0, 1, 2 = x, y, z) in the order written; ``parity`` is +1
    if the written order is cyclic (``xyz``, ``yzx``, ``zxy``; for proper sequences ``iji``
    with the remaining axis ``k`` appended, i.e. ``iji`` -> ``ijk``) and -1 otherwise.
    ``fixed_axes`` and ``fixed_parity`` describe the equivalent extrinsic sequence (the axes
    reversed for an intrinsic one, with its angles reversed too), which the algorithms use.
    """

    name: str
    extrinsic: bool
    axes: tuple
    proper: bool
    parity: int
    fixed_axes: tuple
    fixed_parity: int

    @property
    def intrinsic(self) -> bool:
        """Return True for an upper case sequence: rotations about moving axes."""
        return not self.extrinsic

    @property
    def tait_bryan(self) -> bool:
        """Return True for a sequence of three different axes."""
        return not self.proper


def _parity(i: int, j: int, k: int) -> int:
    """Return +1 for a cyclic order of the three different indices, -1 otherwise."""
    return 1 if (j - i) % 3 == 1 and (k - j) % 3 == 1 else -1


def _make_sequence(name: str) -> EulerSequence:
    """Build the :class:`EulerSequence` of a canonical name."""
    extrinsic = name.islower()
    axes = tuple(_AXES.index(letter) for letter in name.lower())
    proper = axes[0] == axes[2]
    fixed = axes if extrinsic else axes[::-1]
    i, j, k = fixed
    if proper:
        k = 3 - i - j
    # Reversal flips the parity of a Tait-Bryan order and keeps that of a proper one.
    fixed_parity = _parity(i, j, k)
    parity = fixed_parity if (extrinsic or proper) else -fixed_parity
    return EulerSequence(name, extrinsic, axes, proper, parity, fixed, fixed_parity)


_SEQUENCE_OBJECTS = {name: _make_sequence(name) for name in SEQUENCES}
_SEQUENCE_OBJECTS.update(
    {alias: _SEQUENCE_OBJECTS[name] for alias, name in SEQUENCE_ALIASES.items()})

# Per sequence: (sequence, i, j, k, p, proper, extrinsic), with (i, j, k) the fixed axes
# (k = the remaining axis for proper sequences) and p their parity. The algorithms work in the
# canonical frame (e_i, e_j, p e_k), which is right-handed, so that the sequence becomes
# 'xyz' (angle of the third rotation multiplied by p) or 'xyx' (angles unchanged).
_PLANS = {}
for _alias, _seq in _SEQUENCE_OBJECTS.items():
    _i, _j = _seq.fixed_axes[0], _seq.fixed_axes[1]
    _k = 3 - _i - _j
    _PLANS[_alias] = (_seq, _i, _j, _k, _seq.fixed_parity, _seq.proper, _seq.extrinsic)
del _alias, _seq, _i, _j, _k


def _matrix_map(plan: tuple) -> tuple:
    """Return, per entry of R (row major), its canonical source entry and sign."""
    _, i, j, k, p, _, _ = plan
    ax = (i, j, k)
    sign = (1.0, 1.0, float(p))
    source = [0] * 9
    signs = [1.0] * 9
    for row in range(3):
        for col in range(3):
            source[3 * ax[row] + ax[col]] = 3 * row + col
            signs[3 * ax[row] + ax[col]] = sign[row] * sign[col]
    return tuple(source), tuple(signs)


_MATRIX_MAPS = {plan[0].name: _matrix_map(plan) for plan in _PLANS.values()}


def sequence_plan(sequence) -> tuple:
    """
    Return the plan of a sequence: ``(EulerSequence, i, j, k, p, proper, extrinsic)``.

    One precomputed tuple per name (see ``_PLANS``), used by the scalar algorithms here and
    the batch ones in :mod:`rot_convert.core.batch`.

    :raises RotationError: reason ``'sequence'`` for an unknown sequence.
    """
    try:
        return _PLANS[sequence]
    except (KeyError, TypeError):
        pass
    raise _sequence_error(sequence)


def _sequence_error(sequence) -> RotationError:
    """Return the error for an unknown sequence; its message lists the valid forms."""
    return RotationError(f'{_VALID_FORMS}; got {sequence!r}', 'sequence')


def parse_sequence(sequence) -> EulerSequence:
    """
    Return the :class:`EulerSequence` of a sequence name (a dict lookup).

    :param sequence: one of :data:`SEQUENCES` or an alias of :data:`SEQUENCE_ALIASES`.
    :raises RotationError: reason ``'sequence'`` for anything else; the message lists the
        valid forms.
    """
    try:
        return _SEQUENCE_OBJECTS[sequence]
    except (KeyError, TypeError):
        pass
    raise _sequence_error(sequence)
