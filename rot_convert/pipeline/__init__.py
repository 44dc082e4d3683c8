"""
The one path from a message's bytes to what it publishes, shared by the node and the bag.

* :mod:`rot_convert.pipeline.single`: :class:`SinglePipeline`, one orientation per message;
* :mod:`rot_convert.pipeline.pose_array`: :class:`ArrayPipeline`, the N orientations of a
  PoseArray in one batch call;
* :mod:`rot_convert.pipeline.whole`: whole messages in the output conventions, and the
  Euler uncertainty figures taken from them;
* :mod:`rot_convert.pipeline.counts`: :class:`Counts`, what happened to each orientation;
* :mod:`rot_convert.pipeline.status`: what a singularity or rejection status says;
* :mod:`rot_convert.pipeline.names`: the status names, and the settings keys of a status.

Given the bytes of one message and the settings, a pipeline returns the serialized outputs,
the ``~/singularity`` status and updates the counts; the ``converter`` node hands the bytes
to ``publish_raw`` and ``rot-convert bag`` writes them to the output bag, so the two agree by
construction (:func:`create_pipeline` makes the pipeline of an input type for both).
Nothing here imports ROS.
"""

from typing import Any, Callable, Dict, Optional

from rot_convert.cdr.inputs import BATCH_INPUT_TYPES
from rot_convert.pipeline.pose_array import ArrayPipeline
from rot_convert.pipeline.single import SinglePipeline


def create_pipeline(input_type: str, targets: Dict[str, Any], status_name: str,
                    reencode: Callable[[bytes], bytes], max_batch_size: Optional[int] = None,
                    on_note: Optional[Callable[[str], None]] = None, **common: Any) -> Any:
    """
    Return the pipeline of ``input_type``: an :class:`ArrayPipeline` or a :class:`SinglePipeline`.

    ``common``: the keyword arguments both take (``counts``, ``on_reject``, ``keep``,
    ``output_frame_id``, ``output_world_frame_id``); ``max_batch_size`` is the array
    pipeline's, ``on_note`` the single one's.
    """
    if input_type in BATCH_INPUT_TYPES:
        return ArrayPipeline(targets, status_name, reencode, max_batch_size=max_batch_size,
                             **common)
    return SinglePipeline(input_type, targets, status_name, reencode, on_note=on_note,
                          **common)
