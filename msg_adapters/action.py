"""Action outputs: std_msgs/String label and std_msgs/Float32MultiArray scores.

The scores message is a 1-D multi-array with a single layout dimension labelled
``class`` (size C, stride C) so that generic tools can tell what the axis means;
the class names themselves travel in the checkpoint, not on the wire.
"""

import numpy as np
from std_msgs.msg import Float32MultiArray, MultiArrayDimension, MultiArrayLayout, String

CLASS_DIM_LABEL = 'class'


def label_message(label: str) -> String:
    """Return the String message of an action label."""
    return String(data=label)


def label_from_message(msg: String) -> str:
    """Return the action label of a String message."""
    return msg.data


def scores_message(scores: np.ndarray) -> Float32MultiArray:
    """Return the Float32MultiArray of per-class scores (C,), C >= 1.

    Raises ValueError if ``scores`` is not a non-empty 1-D numeric array.
    """
    values = np.asarray(scores)
    if values.ndim != 1 or values.size == 0 or not np.issubdtype(values.dtype, np.number):
        raise ValueError(
            f'scores must be a non-empty 1-D numeric array, got shape {values.shape} '
            f'dtype {values.dtype}')
    count = values.size
    layout = MultiArrayLayout(
        dim=[MultiArrayDimension(label=CLASS_DIM_LABEL, size=count, stride=count)],
        data_offset=0)
    return Float32MultiArray(layout=layout, data=values.astype(np.float32))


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
