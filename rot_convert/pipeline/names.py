"""
The names of the converter's statuses, and the keys of its settings in them, ROS-free.

A converter names its statuses ``<node>: <kind>``, or ``<node>: <input> <kind>`` for input
``<input>`` of a node with several (``<node>`` its fully qualified name):

* ``conversion``: each input's status on ``/diagnostics``;
* ``summary``: the node-wide one of a node with several inputs;
* ``singularity``: the statuses on ``~/singularity`` (``rot-convert bag`` writes the
  default node name's).

:func:`status_name` builds a name, :func:`parse_status_name` reads one back (a monitor
finding the converters and inputs on ``/diagnostics``). :data:`SETTING_KEYS` and
:data:`NODE_SETTING_KEYS` are the keys of the settings a conversion status carries, as
opposed to its counts.
"""

from typing import NamedTuple, Optional

#: The status of one input on ``/diagnostics``.
CONVERSION = 'conversion'

#: The node-wide status of a node with several inputs.
SUMMARY = 'summary'

#: The statuses on ``~/singularity``.
SINGULARITY = 'singularity'

#: The kinds of status a converter names.
KINDS = (CONVERSION, SUMMARY, SINGULARITY)

#: The node's default fully qualified name.
DEFAULT_NODE = '/rot_convert'

#: Keys of a conversion status that are the input's settings, not counts, in their order.
SETTING_KEYS = ('input type', 'input topic', 'input publishers', 'euler sequence',
                'angle unit', 'quaternion sign', 'unwrap euler', 'outputs', 'convention',
                'frames')

#: Keys of settings of the whole node: in the conversion status of a node with one input,
#: in the summary (only) of a node with several.
NODE_SETTING_KEYS = ('security',)

#: Key of a managed node's lifecycle state (unconfigured, inactive, active): after the
#: node's settings, in the conversion status of a node with one input, in the summary of
#: several.
LIFECYCLE_STATE_KEY = 'lifecycle state'


class StatusName(NamedTuple):
    """A status name read back: the node, the input's name ('' for none) and the kind."""

    node: str
    input_name: str
    kind: str


def status_name(node: str, kind: str, input_name: Optional[str] = None) -> str:
    """Return the name of the ``kind`` status of ``node`` (of its input ``input_name``)."""
    return f'{node}: {input_name} {kind}' if input_name else f'{node}: {kind}'


def parse_status_name(name: str) -> Optional[StatusName]:
    """
    Return what a status name built by :func:`status_name` names, or None.

    Node names hold no ``': '`` and input names no space, so the name splits once on
    ``': '`` and the rest into at most an input and a kind. The node is given as written:
    fully qualified, or bare from converters that named it so.
    """
    node, sep, rest = name.partition(': ')
    if not sep or not node:
        return None
    words = rest.split(' ')
    if words[-1] not in KINDS or len(words) > 2 or not all(words):
        return None
    return StatusName(node, words[0] if len(words) == 2 else '', words[-1])
