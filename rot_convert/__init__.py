"""Orientation conversions for ROS 2: a pure-Python core, a node and a command line."""

from rot_convert import lazy_messages

__version__ = '0.1.0'

# The node imports the message classes it uses, not every class of their packages.
lazy_messages.install()
