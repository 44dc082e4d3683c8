"""
The command line of every executable: ``-p``, ``--params-file`` and checking them, by table.

rcl reads the ROS arguments itself; this reads them too, before rclpy starts, so that a bad
value is one line naming the parameter rather than a traceback, whichever executable it is:

* :func:`split_ros_arguments`: the arguments outside and inside ``--ros-args``;
* :func:`parameter_sources`: every value of ``-p`` and of the params files for one node,
  in command-line order (the later one wins, as in ROS);
* :func:`check_sources`: check each value with a parameter table
  (:mod:`rot_convert.node.parameters`); return the warnings for the log;
* :func:`run`: what each executable's ``main`` does: check the command line, then spin the
  node; a bad value is one line on stderr and exit status 2.
"""

import re
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple

from rot_convert.node.parameters import check_value
from rot_convert.node.parameters import ConfigurationError
from rot_convert.node.parameters import show
from rot_convert.node.parameters import Table
import yaml


class ParameterSource(NamedTuple):
    """One value of one parameter on the command line: where it came from, name, value."""

    where: str
    name: str
    value: Any


#: ROS arguments that take a value we do not need (skipped with it).
_ROS_FLAGS_WITH_VALUE = ('--log-level', '--log-file-name', '-e', '--enclave',
                         '--log-config-file')


def _node_identity(ros_args: Sequence[str], default_name: str) -> Tuple[str, str]:
    """Return (namespace, name) of the node after ``-r __ns:=`` and ``-r __node:=``."""
    namespace, name = '/', default_name
    for flag, value in zip(ros_args, ros_args[1:]):
        if flag in ('-r', '--remap') and ':=' in value:
            key, _, target = value.rpartition(':=')
            key = key.split(':')[-1]
            if key == '__ns':
                namespace = '/' + target.strip('/')
            elif key in ('__node', '__name'):
                name = target
    return namespace, name


def split_ros_arguments(argv: Sequence[str]) -> Tuple[List[str], List[str]]:
    """
    Return (the arguments outside every ``--ros-args`` section, those inside), in order.

    A section runs from ``--ros-args`` to ``--`` or the end, as rcl reads it; the markers
    themselves are in neither list.
    """
    outside: List[str] = []
    inside: List[str] = []
    within = False
    for arg in argv:
        if arg == '--ros-args':
            within = True
        elif arg == '--':
            within = False
        else:
            (inside if within else outside).append(arg)
    return outside, inside


def _file_keys_apply(key: str, fqn: str) -> bool:
    """Return True if a params-file node key (``/**``, ``name``, ``/ns/*``) names ``fqn``."""
    if key == '/**':
        return True
    pattern = re.escape('/' + key.lstrip('/')).replace(r'/\*\*', '(/[^/]+)*')
    return re.fullmatch(pattern.replace(r'\*', '[^/]*'), fqn) is not None


def _file_sources(path: str, fqn: str) -> List[ParameterSource]:
    """Return the values a params file gives the node ``fqn``, wildcard entries first."""
    where = f'--params-file {path}'
    try:
        with open(path, encoding='utf-8') as stream:
            content = yaml.safe_load(stream)
    except OSError as error:
        raise ConfigurationError(f'params file {path}: {error.strerror}') from None
    except yaml.YAMLError as error:
        first = str(error).splitlines()[0]
        raise ConfigurationError(f'params file {path} is not valid YAML: {first}') from None
    if not isinstance(content, dict):
        raise ConfigurationError(
            f'params file {path}: expected node names with ros__parameters, got '
            f'{type(content).__name__}')
    keys = [k for k in content if isinstance(k, str) and _file_keys_apply(k, fqn)]
    keys.sort(key=lambda k: k != '/**')
    sources = []
    for key in keys:
        entry = content[key]
        if not isinstance(entry, dict) or not isinstance(entry.get('ros__parameters'), dict):
            raise ConfigurationError(
                f'params file {path}: {key} has no ros__parameters mapping')
        for name, value in _flatten(entry['ros__parameters']):
            sources.append(ParameterSource(where, name, value))
    return sources


def _flatten(mapping: Dict[Any, Any], prefix: str = '') -> List[Tuple[str, Any]]:
    """Return (dotted name, value) of a parameters mapping: a nested mapping is a prefix."""
    out = []
    for key, value in mapping.items():
        name = prefix + str(key)
        if isinstance(value, dict):
            out.extend(_flatten(value, name + '.'))
        else:
            out.append((name, value))
    return out


def parameter_sources(argv: Sequence[str], node_name: str = 'rot_convert'
                      ) -> List[ParameterSource]:
    """
    Return every parameter value of the command line for the node, in command-line order.

    Reads ``-p``/``--param NAME:=VALUE`` (the value is YAML, as ROS reads it; a
    ``node:NAME:=VALUE`` for another node is skipped) and ``--params-file FILE`` (the
    entries for ``/**`` and for the node's fully qualified name). ROS applies them in this
    order: the later one wins.

    :raises ConfigurationError: for a params file that cannot be read.
    """
    _, ros_args = split_ros_arguments(argv)
    namespace, name = _node_identity(ros_args, node_name)
    fqn = namespace.rstrip('/') + '/' + name
    sources: List[ParameterSource] = []
    i = 0
    while i < len(ros_args):
        flag = ros_args[i]
        value = ros_args[i + 1] if i + 1 < len(ros_args) else None
        if flag in ('-p', '--param') and value is not None:
            key, sep, text = value.partition(':=')
            if sep:
                target, _, key = key.rpartition(':')
                if not target or target in (name, fqn, fqn.lstrip('/')):
                    try:
                        parsed = yaml.safe_load(text) if text else ''
                    except yaml.YAMLError:
                        parsed = text
                    sources.append(ParameterSource(f'-p {value}', key, parsed))
            i += 2
        elif flag == '--params-file' and value is not None:
            sources.extend(_file_sources(value, fqn))
            i += 2
        elif flag in ('-r', '--remap') + _ROS_FLAGS_WITH_VALUE:
            i += 2
        else:
            i += 1
    return sources


def check_sources(table: Table, sources: Sequence[ParameterSource], *,
                  row_of: Optional[Callable[[str], Optional[str]]] = None,
                  finish: Optional[Callable[[Dict[str, Any]], Any]] = None) -> List[str]:
    """
    Check every parameter value of the command line with ``table``; return warnings for the log.

    Each value is checked on its own, so a bad value is reported even where ROS would
    silently drop it (a ``-p`` of another type than a params file's). ``row_of`` returns
    the row a name is checked by, or None for a name that is no parameter (default: the
    name, if in ``table``); ``finish`` checks the values the node ends up with together
    (each name's last value). A warning says when a params file later on the command line
    overrides a ``-p`` value, and when a name is not a parameter of the node.

    :raises ConfigurationError: for the first bad value.
    """
    def find_row(name: str) -> Optional[str]:
        if row_of is not None:
            return row_of(name)
        return name if name in table else None

    warnings = []
    explicit: Dict[str, Tuple[ParameterSource, Any]] = {}   # the last -p of each name
    final: Dict[str, Any] = {}
    for source in sources:
        row = find_row(source.name)
        if row is None:
            if source.name != 'use_sim_time' and not source.name.startswith('qos_overrides'):
                warnings.append(
                    f'{source.name} ({source.where}) is not a parameter of this node; '
                    'it has no effect')
            continue
        value = check_value(table, source.name, source.value, source.where, row)
        if source.where.startswith('-p'):
            explicit[source.name] = (source, value)
        elif source.name in explicit and explicit[source.name][1] != value:
            warnings.append(
                f'{source.name}: {explicit[source.name][0].where} is overridden by the later '
                f'{source.where} ({show(value)}); ROS applies parameter sources in '
                'command-line order and the later one wins')
        final[source.name] = value
    if finish is not None:
        finish(final)
    return warnings


def check_arguments(table: Table, argv: Sequence[str], node_name: str) -> List[str]:
    """
    Check the command line of the node ``node_name`` with ``table``; return warnings.

    What ``main`` of an executable with one plain table (``monitor``, ``demo_source``)
    checks before rclpy starts.

    :raises ConfigurationError: for the first bad value.
    """
    return check_sources(table, parameter_sources(argv, node_name))
