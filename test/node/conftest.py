"""
The fixtures of the node's tests: converters built in the test's private Context.

* ``several``: a converter named ``several`` with the inputs ``a`` (quaternion) and ``b``
  (imu), not spun: its channels, parameters and ``/diagnostics`` are driven directly.
"""

from typing import Any, Iterator

import pytest
from rclpy.parameter import Parameter
from rot_convert.node.converter import ConverterNode


@pytest.fixture
def several(ros_context: Any) -> Iterator[ConverterNode]:
    """Yield a converter with the inputs a (quaternion) and b (imu), not spun."""
    node = ConverterNode('several', context=ros_context, parameter_overrides=[
        Parameter('inputs', value=['a', 'b']), Parameter('a.input_type', value='quaternion'),
        Parameter('b.input_type', value='imu')])
    try:
        yield node
    finally:
        node.destroy_node()
