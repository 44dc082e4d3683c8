"""
The commands: ``rot-convert`` and ``rot-convert bag``, ROS-free.

* :mod:`rot_convert.cli.command`: the ``rot-convert`` command (one orientation), which
  dispatches ``--stdin`` and ``rot-convert bag``;
* :mod:`rot_convert.cli.stdin`: ``rot-convert --stdin``, lines converted as they arrive;
* :mod:`rot_convert.cli.options`: the option scanner of both commands;
* :mod:`rot_convert.cli.display`: numbers and lines for a terminal, shared with the demo;
* :mod:`rot_convert.cli.bag`: ``rot-convert bag``.
"""
