"""
The ROS side: everything that imports rclpy, around the ROS-free pipeline.

* :mod:`rot_convert.node.converter`: the ``converter`` node;
* :mod:`rot_convert.node.channel`: one input of the node, its topics, pipeline and counts;
* :mod:`rot_convert.node.topics`: the raw subscription and the output publishers;
* :mod:`rot_convert.node.params`: its parameter table; :mod:`rot_convert.node.settings`: its
  values checked together into ``Settings``;
* :mod:`rot_convert.node.parameters`: the parameter tables of every executable, their checks;
  :mod:`rot_convert.node.command_line`: ``-p`` and params files, checked by table;
* :mod:`rot_convert.node.usage`: the ``converter --help`` text;
* :mod:`rot_convert.node.diagnostics`: ``/diagnostics``, the counters and the rate meter;
* :mod:`rot_convert.node.qos_events`: incompatible QoS and lost messages, counted and logged;
* :mod:`rot_convert.node.graph`: endpoints of another message type on the node's topics;
* :mod:`rot_convert.node.reencode`: another CDR encoding to little-endian plain CDR;
* :mod:`rot_convert.node.runtime`: QoS profiles, the executor choice, signals, ``--help``;
* :mod:`rot_convert.node.security`: DDS security as rcl applies it, and its one-line errors;
* :mod:`rot_convert.node.executor`: ``WaitSetExecutor``, the node's default executor, and the
  checked rclpy internals;
* :mod:`rot_convert.node.messages`: ROS names of message classes, DiagnosticStatus levels.
"""
