"""Decoding of the predictor's input messages into (body id, Frame) pairs for the core.

``input_type`` selects the message: a PoseArray carries one body (id 0); a
body-tracking MarkerArray (Azure Kinect driver convention) carries any number, read
up to ``max_bodies_per_message`` of them (the rest left unread and counted), and bodies
it cannot use are returned as issues for the diagnostics. Both are read from their
serialised bytes too (the node subscribes raw, offline replay reads bag bytes).
"""

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

from msg_adapters.body_tracking import (
    BodyFrames,
    BodyIssue,
    bodies_from_marker_array,
    bodies_from_marker_array_cdr,
)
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
#: ``ngc_ros.data.body_frame.BodyFrame``.
FrameOfBody = tuple[int, Frame]


@dataclass(frozen=True)
class DecodedInput:
    """The frames of one input message and the bodies it had to leave out."""

    frames: list[FrameOfBody]
    issues: tuple[BodyIssue, ...] = ()
    #: Why the message could not be read at all (raw bytes that are not the message).
    undecodable: str | None = None
    #: Markers left unread beyond the per-message body cap (body-tracking input).
    markers_over_cap: int = 0


class InputDecoder(NamedTuple):
    """A subscribable message type and the functions that decode it.

    ``decode`` takes the message object, ``decode_cdr`` its serialised bytes, to the same
    result (the node subscribes raw, offline replay reads bag bytes); ``decode_cdr``
    raises ``msg_adapters.cdr.CdrFormatError`` on bytes that are not the message.
    """

    msg_type: type
    decode: Callable[[Any], DecodedInput]
    decode_cdr: Callable[[bytes], DecodedInput]


def input_decoder(input_type: str, joint_count: int, max_bodies: int) -> InputDecoder:
    """Return the decoder of ``input_type`` (one of INPUT_TYPES).

    ``joint_count`` is the joints per body of a body-tracking array (the input
    layout's size); a PoseArray's joint count is checked by the core instead.
    ``max_bodies`` is the most bodies read from one body-tracking array.
    """
    if input_type == 'pose_array':
        return InputDecoder(PoseArray, _decode_pose_array, _decode_pose_array_cdr)
    if input_type == 'body_markers':
        return InputDecoder(
            MarkerArray,
            lambda msg: _body_input(bodies_from_marker_array(msg, joint_count, max_bodies)),
            lambda data: _body_input(bodies_from_marker_array_cdr(data, joint_count,
                                                                  max_bodies)))
    raise ValueError(f'input_type must be one of {INPUT_TYPES}, got {input_type!r}')


def _frame(stamped: StampedJoints) -> Frame:
    return Frame(stamp_ns=stamped.stamp_ns, joints=stamped.joints, frame_id=stamped.frame_id,
                 stamp_valid=stamped.stamp_valid)


def _decode_pose_array(msg: PoseArray) -> DecodedInput:
    return DecodedInput([(SINGLE_BODY_ID, _frame(joints_from_pose_array(msg)))])


def _decode_pose_array_cdr(data: bytes) -> DecodedInput:
    return DecodedInput([(SINGLE_BODY_ID, _frame(joints_from_pose_array_cdr(data)))])


def _body_input(result: BodyFrames) -> DecodedInput:
    return DecodedInput([(body_id, _frame(stamped)) for body_id, stamped in result.bodies.items()],
                        result.issues, markers_over_cap=result.markers_over_cap)
