"""Action outputs: std_msgs/String label and std_msgs/Float32MultiArray scores.

The scores message is a 1-D multi-array with a single layout dimension labelled
``class`` (size C, stride C) so that generic tools can tell what the axis means;
the class names themselves travel in the checkpoint, not on the wire.

:func:`label_cdr` and :func:`scores_cdr` give the same messages serialised, written
straight from the values (see :mod:`msg_adapters.cdr`): the node publishes them and
offline replay writes them for every prediction, where building the rclpy message and
serialising it cost more than the rest of the prediction's output together.
"""

import numpy as np
from std_msgs.msg import Float32MultiArray, MultiArrayDimension, MultiArrayLayout, String

from msg_adapters.cdr import CdrWriter

CLASS_DIM_LABEL = 'class'


def label_message(label: str) -> String:
    """Return the String message of an action label."""
    return String(data=label)


def label_cdr(label: str) -> bytes:
    """Return :func:`label_message` serialised."""
    writer = CdrWriter()
    writer.string(label)
    return writer.data()


def label_from_message(msg: String) -> str:
    """Return the action label of a String message."""
    return msg.data


def scores_message(scores: np.ndarray) -> Float32MultiArray:
    """Return the Float32MultiArray of per-class scores (C,), C >= 1.

    Raises ValueError if ``scores`` is not a non-empty 1-D numeric array.
    """
    values = _checked_scores(scores)
    count = values.size
    layout = MultiArrayLayout(
        dim=[MultiArrayDimension(label=CLASS_DIM_LABEL, size=count, stride=count)],
        data_offset=0)
    return Float32MultiArray(layout=layout, data=values.astype(np.float32))


def scores_cdr(scores: np.ndarray) -> bytes:
    """Return :func:`scores_message` serialised; raises ValueError as it does."""
    values = _checked_scores(scores).astype('<f4')
    writer = CdrWriter()
    writer.uint32(1)  # layout.dim: one dimension
    writer.string(CLASS_DIM_LABEL)
    writer.uint32(values.size)  # size
    writer.uint32(values.size)  # stride
    writer.uint32(0)  # layout.data_offset
    writer.uint32(values.size)
    writer.put(values.tobytes(), 4)
    return writer.data()


def _checked_scores(scores: np.ndarray) -> np.ndarray:
    """``scores`` as an array; ValueError unless it is non-empty, 1-D and numeric."""
    values = np.asarray(scores)
    if values.ndim != 1 or values.size == 0 or not np.issubdtype(values.dtype, np.number):
        raise ValueError(
            f'scores must be a non-empty 1-D numeric array, got shape {values.shape} '
            f'dtype {values.dtype}')
    return values


def scores_from_message(msg: Float32MultiArray) -> np.ndarray:
    """Return the (C,) float32 scores of a message written by :func:`scores_message`.

    Raises ValueError unless the layout has exactly one dimension, labelled
    ``class``, whose size and stride match the data length, at offset 0.
    """
    dims = msg.layout.dim
    count = len(msg.data)
    if (len(dims) != 1 or dims[0].label != CLASS_DIM_LABEL or dims[0].size != count
            or dims[0].stride != count or msg.layout.data_offset != 0):
        layout = [(d.label, d.size, d.stride) for d in dims]
        raise ValueError(
            f"scores layout must be one dim ('{CLASS_DIM_LABEL}', {count}, {count}) at offset 0, "
            f'got {layout} at offset {msg.layout.data_offset}')
    return np.array(msg.data, dtype=np.float32)
