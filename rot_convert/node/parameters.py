"""
Parameter tables: one mechanism for the parameters of every executable of the package.

Each executable (``converter``, ``monitor``, ``demo_source``) has one table, a dict of
parameter name to :class:`Row`: its default, its descriptor (description, type, range,
read-only), the words that say what it takes, and a check of the values its type allows.
The rows are built with :func:`number`, :func:`whole`, :func:`flag`, :func:`text`,
:func:`choice`, :func:`text_list` and :func:`number_list`, so that the descriptor, the
check and the words cannot disagree.

* :func:`check_value`: a value as the parameter takes it (an integer for a floating-point
  parameter is that number, a frame name in either case its canonical spelling), or
  :class:`ConfigurationError` in one line naming the parameter, what it got and what it takes;
* :func:`coerce_parameter`: the same conversions for a change at run time (``ros2 param set``);
* :func:`give_checked_overrides`: the values a node starts with, checked, handed to rclpy as
  the parameter's type, before the node declares its parameters (:func:`declare`).

Nothing here needs a node but the last two, which take one.
"""

import copy
import math
import textwrap
from typing import Any, Callable, Dict, List, Mapping, NamedTuple, Optional, Sequence

from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import IntegerRange
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.msg import ParameterType

#: QoS names accepted by every ``*_qos`` parameter (the profiles of ``runtime.qos_profile``).
QOS_NAMES = ('sensor_data', 'reliable', 'system_default')

#: The descriptor types of the arrays an empty list may be given for.
_ARRAYS = (ParameterType.PARAMETER_STRING_ARRAY, ParameterType.PARAMETER_DOUBLE_ARRAY)


class ConfigurationError(ValueError):
    """Raise for a parameter value that the executable cannot run with."""


class Row(NamedTuple):
    """One parameter of a table: default, descriptor, what it takes, and how it is checked."""

    default: Any
    descriptor: ParameterDescriptor
    expected: str
    # Return the value as the parameter takes it, or None for a value it does not take;
    # the value given is already of the descriptor's type (an int made a float).
    check: Callable[[Any], Any]


#: A table: every parameter of one executable, by name, in the order of its ``--help``.
Table = Mapping[str, Row]


def _descriptor(description: str, type_: int, read_only: bool, constraints: str,
                **ranges: Any) -> ParameterDescriptor:
    return ParameterDescriptor(description=description, type=type_, read_only=read_only,
                               additional_constraints=constraints, **ranges)


def _as_number(value: Any) -> Optional[float]:
    """Return ``value`` as a float if it is a number (an int too, never a bool)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value)


def number(default: float, description: str, low: float, high: float, *,
           read_only: bool = False, expected: str = '') -> Row:
    """Return a floating-point parameter from ``low`` to ``high`` (an integer is a number)."""
    def check(value: Any) -> Any:
        value = _as_number(value)
        return value if value is not None and math.isfinite(value) and (
            low <= value <= high) else None
    return Row(default, _descriptor(
        description, ParameterType.PARAMETER_DOUBLE, read_only, '',
        floating_point_range=[FloatingPointRange(from_value=low, to_value=high, step=0.0)]),
        expected or f'a number from {low:g} to {high:g}', check)


def whole(default: int, description: str, low: int, high: int, *,
          read_only: bool = False) -> Row:
    """Return an integer parameter from ``low`` to ``high``."""
    def check(value: Any) -> Any:
        ok = isinstance(value, int) and not isinstance(value, bool) and low <= value <= high
        return value if ok else None
    return Row(default, _descriptor(
        description, ParameterType.PARAMETER_INTEGER, read_only, '',
        integer_range=[IntegerRange(from_value=low, to_value=high, step=1)]),
        f'a whole number from {low} to {high}', check)


def flag(default: bool, description: str, *, read_only: bool = False) -> Row:
    """Return a boolean parameter."""
    return Row(default, _descriptor(description, ParameterType.PARAMETER_BOOL, read_only, ''),
               'true or false', lambda value: value if isinstance(value, bool) else None)


def text(default: str, description: str, *, read_only: bool = False, constraints: str = '',
         expected: str = 'a string', check: Optional[Callable[[str], Any]] = None) -> Row:
    """
    Return a string parameter; ``check`` returns the string as taken, or None to refuse it.

    ``check`` may raise ValueError for a value it refuses, too.
    """
    def checked(value: Any) -> Any:
        if not isinstance(value, str):
            return None
        if check is None:
            return value
        try:
            return check(value)
        except ValueError:
            return None
    return Row(default, _descriptor(description, ParameterType.PARAMETER_STRING, read_only,
                                    constraints), expected, checked)


def choice(default: str, description: str, choices: Sequence[str], *,
           read_only: bool = False, any_case: bool = False) -> Row:
    """
    Return a parameter that takes one of ``choices``.

    With ``any_case``, ``NED`` is ``ned``: the value is taken in the spelling of
    ``choices``.
    """
    by_key = {(c.lower() if any_case else c): c for c in choices}
    return text(default, description, read_only=read_only, constraints=', '.join(choices),
                expected='one of ' + ', '.join(choices),
                check=lambda v: by_key.get(v.lower() if any_case else v))


def text_list(default: List[str], description: str, expected: str, *,
              check: Callable[[List[str]], bool], read_only: bool = False,
              constraints: str = '') -> Row:
    """Return a list-of-strings parameter whose list ``check`` accepts."""
    def checked(value: Any) -> Any:
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            return None
        return list(value) if check(list(value)) else None
    return Row(default, _descriptor(description, ParameterType.PARAMETER_STRING_ARRAY,
                                    read_only, constraints), expected, checked)


def number_list(default: List[float], description: str, length: int, expected: str, *,
                read_only: bool = False, constraints: str = '') -> Row:
    """Return a list of ``length`` finite numbers (integers are numbers: ``[0, 0, 90]``)."""
    def check(value: Any) -> Any:
        if not isinstance(value, (list, tuple)) or len(value) != length:
            return None
        numbers = [_as_number(v) for v in value]
        ok = all(v is not None and math.isfinite(v) for v in numbers)
        return numbers if ok else None
    return Row(default, _descriptor(description, ParameterType.PARAMETER_DOUBLE_ARRAY,
                                    read_only, constraints), expected, check)


def show(value: Any) -> str:
    """Write a parameter value as a user typed it (YAML-like, strings quoted)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(show(v) for v in value) + ']'
    return repr(value)


def check_value(table: Table, name: str, value: Any, where: str = '',
                row: Optional[str] = None) -> Any:
    """
    Return ``value`` as parameter ``name`` of ``table`` takes it, or raise ConfigurationError.

    ``row`` is the row of the table that ``name`` is checked by (default: ``name`` itself).
    The error names the parameter, the value given (and ``where`` it came from: ``-p ...``
    or ``--params-file ...``) and what is expected, in one line.
    """
    entry = table[row or name]
    checked = entry.check(value)
    if checked is None:
        source = f' ({where})' if where else ''
        raise ConfigurationError(f'{name}: got {show(value)}{source}; expected {entry.expected}')
    return checked


def check_values(table: Table, values: Dict[str, Any]) -> Dict[str, Any]:
    """Return every value of ``values`` that is a parameter of ``table``, checked."""
    return {name: check_value(table, name, value) for name, value in values.items()
            if name in table}


def declare(node: Any, table: Table, skip: Sequence[str] = ()) -> None:
    """Declare every parameter of ``table`` but ``skip`` on ``node``, with its descriptor."""
    for name, entry in table.items():
        if name not in skip:
            node.declare_parameter(name, entry.default, copy.deepcopy(entry.descriptor))


def declare_checked(node: Any, table: Table, warnings: Sequence[str] = ()) -> None:
    """
    Check the values ``node`` starts with, declare every parameter of ``table``, log warnings.

    :raises ConfigurationError: for a value the table does not take.
    """
    give_checked_overrides(node, table, lambda given: check_values(table, given))
    declare(node, table)
    for warning in warnings:
        node.get_logger().warning(warning)


def help_rows(table: Table, width: int = 88) -> List[str]:
    """
    Return the parameters of ``table`` for a ``--help`` text, each with what it takes.

    Each is ``  name (default[, read-only])``, then its description and the words of what
    it takes, wrapped to ``width`` columns under it.
    """
    lines = []
    for name, entry in table.items():
        default = entry.default
        shown = ('[' + ', '.join(map(str, default)) + ']' if isinstance(default, list)
                 else str(default) if default != '' else "''")
        flag = ', read-only' if entry.descriptor.read_only else ''
        lines.append(f'  {name} ({shown}{flag})')
        lines.extend(textwrap.wrap(
            f'{entry.descriptor.description}; {entry.expected}', width,
            initial_indent=' ' * 6, subsequent_indent=' ' * 6))
    return lines


def node_overrides(node: Any) -> Optional[Dict[str, Any]]:
    """
    Return the node's parameter overrides (rclpy's ``Node._parameter_overrides``), or None.

    rclpy keeps the values of ``-p``, params files and ``parameter_overrides`` there
    until each parameter is declared; it has no public way to read them. None when this
    rclpy keeps them otherwise: the command line was checked before rclpy started anyway.
    """
    overrides = getattr(node, '_parameter_overrides', None)
    return overrides if isinstance(overrides, dict) else None


def give_checked_overrides(node: Any, table: Table,
                           check: Callable[[Dict[str, Any]], Dict[str, Any]],
                           row_of: Optional[Callable[[str], Optional[str]]] = None
                           ) -> Dict[str, Any]:
    """
    Check the values ``node`` starts with; hand rclpy each as the type it is declared with.

    ``row_of`` returns the row of ``table`` a name is checked by, or None for a name that
    is no parameter (default: the name, if in ``table``); ``check`` returns the values of
    the parameters checked (or raises ConfigurationError). Each checked value replaces the
    override, typed as its row's descriptor, so that ``declare_parameter`` takes an integer
    for a floating-point parameter (or ``NED`` for ``ned``) rather than raising
    InvalidParameterTypeException. Return the checked values.
    """
    from rclpy.parameter import Parameter
    overrides = node_overrides(node)
    if overrides is None:
        return {}
    rows = {}
    for name in overrides:
        row = row_of(name) if row_of is not None else (name if name in table else None)
        if row is not None:
            rows[name] = row
    given = {name: overrides[name].value for name in rows}
    checked = check(given)
    for name, value in checked.items():
        if name in rows and value is not given[name]:
            kind = Parameter.Type(table[rows[name]].descriptor.type)
            overrides[name] = Parameter(name, type_=kind, value=value)
    return checked


def coerce_parameter(table: Table, parameter: Any, row: Optional[str] = None) -> Any:
    """
    Return a runtime change of parameter ``parameter`` (an rclpy Parameter) as its type.

    An integer for a floating-point parameter becomes that number; an empty list, which
    ``ros2 param set`` and rcl type as a list of booleans, becomes an empty list of the
    parameter's type, so that the node's own check answers rather than rclpy's type error.
    Anything else is returned as it is.
    """
    from rclpy.parameter import Parameter
    entry = table.get(row or parameter.name)
    if entry is None:
        return parameter
    kind = entry.descriptor.type
    if kind == ParameterType.PARAMETER_DOUBLE and parameter.type_ == Parameter.Type.INTEGER:
        return Parameter(parameter.name, value=float(parameter.value))
    if (kind in _ARRAYS and parameter.type_ != Parameter.Type(kind)
            and isinstance(parameter.value, (list, tuple)) and len(parameter.value) == 0):
        return Parameter(parameter.name, type_=Parameter.Type(kind), value=[])
    return parameter
