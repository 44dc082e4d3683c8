"""
The demo graph of ``make run``: a source, the converter and a terminal monitor.

* :mod:`rot_convert.demo.source`: the ``demo_source`` node, orientations that pass through
  gimbal lock and an occasional bad sample;
* :mod:`rot_convert.demo.monitor`: the ``monitor`` node, the converter's outputs and
  diagnostics as lines for a terminal, formatted by :mod:`rot_convert.demo.monitor_format`;
* :mod:`rot_convert.demo.run`: ``make run``, the three installed executables in one terminal.
"""
