"""
The one path from a message's bytes to what it publishes, shared by the node and the bag.

* :mod:`rot_convert.pipeline.single`: :class:`SinglePipeline`, one orientation per message;
* :mod:`rot_convert.pipeline.pose_array`: :class:`ArrayPipeline`, the N orientations of a
  PoseArray in one batch call;
* :mod:`rot_convert.pipeline.counts`: :class:`Counts`, what happened to each orientation;
* :mod:`rot_convert.pipeline.status`: what a singularity or rejection status says;
* :mod:`rot_convert.pipeline.names`: the status names, and the settings keys of a status.

Given the bytes of one message and the settings, a pipeline returns the serialized outputs,
the ``~/singularity`` status and updates the counts; the ``converter`` node hands the bytes
to ``publish_raw`` and ``rot-convert bag`` writes them to the output bag, so the two agree by
construction. Nothing here imports ROS.
"""
