"""Prediction bounds: std_msgs/Float32MultiArray, per horizon step and joint, metres.

Topic contract (``/human/predicted_motion/bounds``): ``data[k * N + j]`` is the radius
``r[k, j]`` around point ``k``'s translation ``j`` of the trajectory published for the
same tick, within which the joint lies with the node's ``bound_coverage``. The layout
has three dimensions, so that generic tools see what each axis means and a consumer can
pair the message with its trajectory without a header:

1. ``horizon`` (size H, stride H * N), the trajectory's points in order;
2. ``joint`` (size N, stride N), its ``joint_names`` in order;
3. ``stamp_ns=<integer>`` (size 1, stride 1): the trajectory's ``header.stamp`` as
   integer nanoseconds (``sec * 10**9 + nanosec``), the one field that pairs them.

``data_offset`` is 0. A bounds message is published right after its trajectory, on the
topic of the same body (the ``/body_<k>`` suffix rule of the other outputs).
"""

from typing import NamedTuple

import numpy as np
from std_msgs.msg import Float32MultiArray

from msg_adapters.cdr import CdrWriter

HORIZON_DIM_LABEL = 'horizon'
JOINT_DIM_LABEL = 'joint'
STAMP_DIM_PREFIX = 'stamp_ns='


class PredictionBounds(NamedTuple):
    """The arrays a bounds message carries."""

    radii: np.ndarray   # (H, N) float32, metres
    stamp_ns: int       # the stamp of the trajectory they bound


def bounds_cdr(radii: np.ndarray, stamp_ns: int) -> bytes:
    """The serialised bounds message of ``radii (H, N)`` for the trajectory stamped
    ``stamp_ns``; written straight from the array (see :mod:`msg_adapters.cdr`).

    Raises ValueError unless ``radii`` is a non-empty 2-D array of finite numbers >= 0
    and ``stamp_ns`` >= 0.
    """
    values = np.asarray(radii, dtype=np.float64)
    if values.ndim != 2 or values.size == 0 or not np.isfinite(values).all() or (
            values < 0).any():
        raise ValueError(f'radii must be a non-empty (H, N) array of finite numbers >= 0, '
                         f'got shape {values.shape}')
    if int(stamp_ns) < 0:
        raise ValueError(f'stamp must be >= 0 ns, got {stamp_ns}')
    horizon, joints = values.shape
    writer = CdrWriter()
    writer.uint32(3)  # layout.dim
    for label, size, stride in ((HORIZON_DIM_LABEL, horizon, horizon * joints),
                                (JOINT_DIM_LABEL, joints, joints),
                                (f'{STAMP_DIM_PREFIX}{int(stamp_ns)}', 1, 1)):
        writer.string(label)
        writer.uint32(size)
        writer.uint32(stride)
    writer.uint32(0)  # layout.data_offset
    writer.uint32(values.size)
    writer.put(values.astype('<f4').tobytes(), 4)
    return writer.data()


def bounds_from_message(msg: Float32MultiArray) -> PredictionBounds:
    """The arrays of a bounds message as :func:`bounds_cdr` writes it.

    Raises ValueError unless the layout is the three dimensions of the module text,
    sizes and strides matching the data, at offset 0.
    """
    dims = [(d.label, d.size, d.stride) for d in msg.layout.dim]
    return _checked(dims, msg.layout.data_offset, np.asarray(msg.data, dtype=np.float32))


def _checked(dims: list[tuple[str, int, int]], offset: int, values: np.ndarray
             ) -> PredictionBounds:
    """The bounds of a message's layout ``dims`` and ``values``; ValueError unless valid."""
    if (len(dims) == 3 and dims[0][0] == HORIZON_DIM_LABEL and dims[1][0] == JOINT_DIM_LABEL
            and dims[2][0].startswith(STAMP_DIM_PREFIX)
            and dims[2][0][len(STAMP_DIM_PREFIX):].isdigit() and offset == 0):
        (_, horizon, horizon_stride), (_, joints, joint_stride), (_, one, last) = dims
        if (horizon_stride == horizon * joints == len(values) and joint_stride == joints
                and one == last == 1):
            return PredictionBounds(values.reshape(horizon, joints).astype(np.float32),
                                    int(dims[2][0][len(STAMP_DIM_PREFIX):]))
    raise ValueError(f"bounds layout must be ('{HORIZON_DIM_LABEL}', H, H*N), "
                     f"('{JOINT_DIM_LABEL}', N, N), ('{STAMP_DIM_PREFIX}<ns>', 1, 1) at offset "
                     f'0 for {len(values)} values, got {dims} at offset {offset}')
