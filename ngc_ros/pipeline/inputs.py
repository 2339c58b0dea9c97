"""Decoding of the predictor's input messages into (body id, Frame) pairs for the core.

``input_type`` selects the message: a PoseArray carries one body (id 0); a
body-tracking MarkerArray (Azure Kinect driver convention) carries any number,
and bodies it cannot use are returned as issues for the diagnostics.
"""

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any, NamedTuple

from msg_adapters.body_tracking import BodyIssue, bodies_from_marker_array
from msg_adapters.skeleton import (
    StampedJoints,
    joints_from_pose_array,
    joints_from_pose_array_cdr,
)
from msg_adapters.topics import MarkerArray, PoseArray
from ngc_ros.core.predictor_core import Frame

INPUT_TYPES = ('pose_array', 'body_markers')
SINGLE_BODY_ID = 0

#: One body's frame of an input message: (body id, frame). Not the rigid transform
#: ``ngc_ros.core.body_frame.BodyFrame``.
FrameOfBody = tuple[int, Frame]


@dataclass(frozen=True)
class DecodedInput:
    """The frames of one input message and the bodies it had to leave out."""

    frames: list[FrameOfBody]
    issues: tuple[BodyIssue, ...] = ()
    #: Why the message could not be read at all (raw bytes that are not the message).
    undecodable: str | None = None


class InputDecoder(NamedTuple):
    """A subscribable message type and the function that decodes it.

    ``decode_cdr``, where there is one, decodes the serialised bytes straight to the
    same result (the node subscribes raw, offline replay reads bag bytes); it raises
    ``msg_adapters.cdr.CdrFormatError`` on bytes that are not the message.
    """

    msg_type: type
    decode: Callable[[Any], DecodedInput]
    decode_cdr: Callable[[bytes], DecodedInput] | None = None


def input_decoder(input_type: str, joint_count: int) -> InputDecoder:
    """Return the decoder of ``input_type`` (one of INPUT_TYPES).

    ``joint_count`` is the joints per body of a body-tracking array (the input
    layout's size); a PoseArray's joint count is checked by the core instead.
    """
    if input_type == 'pose_array':
        return InputDecoder(PoseArray, _decode_pose_array, _decode_pose_array_cdr)
    if input_type == 'body_markers':
        return InputDecoder(MarkerArray, partial(_decode_body_markers, joint_count=joint_count))
    raise ValueError(f'input_type must be one of {INPUT_TYPES}, got {input_type!r}')


def _frame(stamped: StampedJoints) -> Frame:
    return Frame(stamp_ns=stamped.stamp_ns, joints=stamped.joints, frame_id=stamped.frame_id,
                 stamp_valid=stamped.stamp_valid)


def _decode_pose_array(msg: PoseArray) -> DecodedInput:
    return DecodedInput([(SINGLE_BODY_ID, _frame(joints_from_pose_array(msg)))])


def _decode_pose_array_cdr(data: bytes) -> DecodedInput:
    return DecodedInput([(SINGLE_BODY_ID, _frame(joints_from_pose_array_cdr(data)))])


def _decode_body_markers(msg: MarkerArray, joint_count: int) -> DecodedInput:
    result = bodies_from_marker_array(msg, joint_count)
    return DecodedInput([(body_id, _frame(stamped)) for body_id, stamped in result.bodies.items()],
                        result.issues)
