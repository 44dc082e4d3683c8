"""
The command-line options of ``rot-convert`` and ``rot-convert bag``, scanned one way.

Hand-written rather than argparse so that numbers such as -1e-3 or -inf are never mistaken
for options (an option starts with ``--``; ``-h`` is the one short one), and every error
is exactly one line. Both commands take the same forms: ``--flag``, ``--name value`` or
``--name=value``, the frame options (``--mounting-rpy-deg R P Y`` takes its three numbers
after spaces), and ``--``, after which every argument is a positional one.
"""

from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple

from rot_convert.core.errors import RotationError
from rot_convert.core.euler import parse_sequence
from rot_convert.core.frames import check_body_frame
from rot_convert.core.frames import check_mounting
from rot_convert.core.frames import check_world_frame
from rot_convert.core.quaternion import SIGN_POLICIES


class UsageError(Exception):
    """A bad command line; the message is the one line the command prints."""


#: The frame options: their keyword of frame_correction, how many values, their check.
FRAME_OPTIONS: Dict[str, Tuple[str, int, Callable[[Any, str], Any]]] = {
    '--input-world-frame': ('input_world_frame', 1, check_world_frame),
    '--input-body-frame': ('input_body_frame', 1, check_body_frame),
    '--mounting-rpy-deg': ('mounting_rpy_deg', 3, check_mounting),
}


#: How the usage names the numbers of each option of several numbers.
METAVARS = {'--mounting-rpy-deg': 'R P Y', '--covariance': 'S11 ... S33',
            '--angular-velocity': 'WX WY WZ'}


def scan(argv: Sequence[str], flags: Sequence[str], valued: Sequence[str],
         hint: str, numbers: Optional[Dict[str, Tuple[str, int, Callable]]] = None
         ) -> Iterator[Tuple[Optional[str], Any]]:
    """
    Yield the arguments of ``argv`` in order as (option, value).

    A positional argument is (None, the argument); ``-h`` and ``--help`` are
    ('--help', True); a flag of ``flags`` is (its name, True); an option of ``valued`` is
    (its name, its text); a frame option is (its name, (frame_correction's keyword, the
    checked value)). Raise :class:`UsageError` for an unknown option (``hint`` names the
    help to see), a flag given a value, or a missing or bad value.
    """
    args = list(argv)
    i = 0
    while i < len(args):
        arg = args[i]
        i += 1
        if arg in ('-h', '--help'):
            yield '--help', True
            continue
        if arg == '--':     # the end of the options, as in every POSIX command
            for rest in args[i:]:
                yield None, rest
            return
        if not arg.startswith('--'):
            yield None, arg
            continue
        name, has_value, value = arg.partition('=')
        if name in FRAME_OPTIONS or (numbers and name in numbers):
            key, checked, i = _frame_option(name, arg, args, i, numbers)
            yield name, (key, checked)
            continue
        if name in flags:
            if has_value:
                raise UsageError(f'option {name} takes no value, got {arg!r}')
            yield name, True
            continue
        if name not in valued:
            raise UsageError(f'unknown option {arg!r} (see {hint})')
        if not has_value:
            if i >= len(args):
                raise UsageError(f'option {name} needs a value')
            value = args[i]
            i += 1
        yield name, value


def _frame_option(name: str, arg: str, args: List[str], i: int,
                  numbers: Optional[Dict[str, Tuple[str, int, Callable]]] = None
                  ) -> Tuple[str, Any, int]:
    """Check the value(s) of a frame option from ``args[i]`` on; return (key, value, next i)."""
    key, count, check = FRAME_OPTIONS[name] if name in FRAME_OPTIONS else numbers[name]
    _, has_value, value = arg.partition('=')
    if count == 1:
        if not has_value:
            if i >= len(args):
                raise UsageError(f'option {name} needs a value')
            value = args[i]
            i += 1
    else:
        if has_value:
            raise UsageError(f'option {name} takes {count} numbers after a space '
                             f'({name} {METAVARS.get(name, "...")}), got {arg!r}')
        if i + count > len(args):
            raise UsageError(f'option {name} takes {count} numbers '
                             f'({name} {METAVARS.get(name, "...")}), got '
                             f'{len(args) - i}: {" ".join(args[i:])!r}')
        value = []
        for token in args[i:i + count]:
            try:
                value.append(float(token))
            except ValueError:
                raise UsageError(f'{name}: not a number: {token!r}') from None
        i += count
    try:
        return key, check(value, name), i
    except RotationError as error:
        raise UsageError(str(error)) from None


def sequence_option(value: str) -> str:
    """Return the canonical name of the ``--sequence`` value, or raise UsageError."""
    try:
        return parse_sequence(value).name
    except RotationError as error:
        raise UsageError(str(error)) from None


def sign_option(value: str, choices: Sequence[str] = SIGN_POLICIES) -> str:
    """Return the ``--quaternion-sign`` value if it is one of ``choices``; else UsageError."""
    if value not in choices:
        raise UsageError(
            f'--quaternion-sign must be one of {", ".join(choices)}, got {value!r}')
    return value
