"""Orientation conversions for ROS 2: a pure-Python core, a node and a command line."""

__version__ = '0.1.0'
