"""
Convert recorded orientations: the ``rot-convert bag`` command.

* :mod:`rot_convert.cli.bag.cdr`: read orientations out of, and write outputs as, CDR bytes;
* :mod:`rot_convert.cli.bag.topics`: convert one topic's messages as the node would;
* :mod:`rot_convert.cli.bag.plot`: the PNG of a converted topic (matplotlib, Agg);
* :mod:`rot_convert.cli.bag.command`: the command line, the bag reading and writing (rosbags).

Nothing in this package imports ROS or rclpy; rosbags and matplotlib are imported only
when the command runs.
"""
