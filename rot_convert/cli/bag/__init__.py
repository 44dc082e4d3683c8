"""
Convert recorded orientations: the ``rot-convert bag`` command.

* :mod:`rot_convert.cli.bag.command`: the run: reading the bag, converting, writing the
  output bag under a temporary name, the summary and the exit status (rosbags);
* :mod:`rot_convert.cli.bag.options`: the command line, :class:`~.options.BagOptions`;
* :mod:`rot_convert.cli.bag.topics`: convert one topic's messages as the node would, through
  the node's pipeline;
* :mod:`rot_convert.cli.bag.sinks`: the CSV files and the progress bar;
* :mod:`rot_convert.cli.bag.writer`: a lean MCAP writer over rosbags';
* :mod:`rot_convert.cli.bag.plot`: the PNG of a converted topic (matplotlib, Agg).

Nothing in this package imports ROS or rclpy; rosbags and matplotlib are imported only
when the command runs.
"""
