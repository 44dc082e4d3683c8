"""
The commands: ``rot-convert`` and ``rot-convert bag``, ROS-free.

* :mod:`rot_convert.cli.command`: the ``rot-convert`` command (one orientation, or lines on
  stdin), which dispatches ``rot-convert bag``;
* :mod:`rot_convert.cli.display`: numbers and lines for a terminal, shared with the demo.
"""
