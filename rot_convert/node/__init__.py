"""
The ROS side: everything that imports rclpy, around the ROS-free pipeline.

* :mod:`rot_convert.node.converter`: the ``converter`` node;
* :mod:`rot_convert.node.params`: its parameter table; :mod:`rot_convert.node.settings`: its
  values checked together into ``Settings``;
* :mod:`rot_convert.node.parameters`: the parameter tables of every executable, their checks;
  :mod:`rot_convert.node.command_line`: ``-p`` and params files, checked by table;
* :mod:`rot_convert.node.diagnostics`: ``/diagnostics``, the counters and the rate meter;
* :mod:`rot_convert.node.graph`: endpoints of another message type on the node's topics;
* :mod:`rot_convert.node.runtime`: QoS profiles, the executor choice, signals, ``--help``;
* :mod:`rot_convert.node.executor`: ``WaitSetExecutor``, the node's default executor;
* :mod:`rot_convert.node.messages`: ROS names of message classes, DiagnosticStatus levels.
"""
