"""Write a motion into a skeleton bag: the node's input, as a tracker would publish it.

Frames go on the skeleton topic either as `geometry_msgs/PoseArray` (one body, the topic
contract's default input) or as a body-tracking `visualization_msgs/MarkerArray` (every
body, marker id = body_id * 100 + joint index). With a known action the label goes on
`/human/action/ground_truth` (std_msgs/String) with every frame. Log time equals the
capture stamp. The messages are built by `msg_adapters`, as everywhere else.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from geometry_msgs.msg import PoseArray
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from msg_adapters.body_tracking import body_marker_array
from msg_adapters.skeleton import pose_array_from_joints
from ngc_ros.bags.dataset_motion import DatasetMotion
from ngc_ros.bags.message_types import type_name_of
from ngc_ros.bags.writer import BagWriter
from ngc_ros.data.tracker_stream import TrackerImperfections, capture_times, sample_motion
from ngc_ros.pipeline.contract import GROUND_TRUTH_TOPIC, SKELETON_TOPIC

#: Default bag start: a fixed instant (2023-11-14T22:13:20Z), so output never depends
#: on when a bag was made.
DEFAULT_START_NS = 1_700_000_000 * 10**9
DEFAULT_FRAME_ID = 'world'
#: Skeleton message kinds (the node's `input_type` values) and their message types.
MESSAGE_KINDS = {'pose_array': PoseArray, 'body_markers': MarkerArray}
BODY_TRACKING_TOPIC = '/body_tracking_data'


@dataclass(frozen=True)
class StreamSettings:
    """How the motion is delivered: rate, imperfections, time origin, message kind."""

    rate_hz: float = 30.0
    imperfections: TrackerImperfections = TrackerImperfections()
    start_ns: int = DEFAULT_START_NS
    frame_id: str = DEFAULT_FRAME_ID
    message: str = 'pose_array'
    topic: str | None = None
    """Skeleton topic; None = /human/skeleton for PoseArray, /body_tracking_data else."""

    @property
    def skeleton_topic(self) -> str:
        """The topic the frames are written to."""
        if self.topic is not None:
            return self.topic
        return SKELETON_TOPIC if self.message == 'pose_array' else BODY_TRACKING_TOPIC


def skeleton_messages(motion: DatasetMotion, settings: StreamSettings
                      ) -> list[tuple[int, object]]:
    """(stamp ns, message) of every delivered frame that shows at least one body."""
    if settings.message not in MESSAGE_KINDS:
        raise ValueError(f'message must be one of {", ".join(MESSAGE_KINDS)}, got '
                         f'{settings.message!r}')
    times = capture_times(motion.duration_s, settings.rate_hz, settings.imperfections)
    frames = sample_motion(motion.positions, motion.fps, times)
    messages = []
    for time_s, bodies in zip(times, frames, strict=True):
        stamp = settings.start_ns + int(round(time_s * 1e9))
        present = {b: joints for b, joints in enumerate(bodies) if np.isfinite(joints).all()}
        if settings.message == 'pose_array':
            if 0 in present:
                messages.append((stamp, pose_array_from_joints(present[0], stamp,
                                                               settings.frame_id)))
        elif present:
            messages.append((stamp, body_marker_array(present, stamp, settings.frame_id)))
    return messages


def provenance(motion: DatasetMotion, settings: StreamSettings) -> dict[str, str]:
    """What a bag was made from, for its metadata `custom_data` (no paths, no clock)."""
    noise = settings.imperfections
    return {
        'ngc_ros.source': motion.source.name,
        'ngc_ros.layout': motion.layout,
        'ngc_ros.label': motion.label or '',
        'ngc_ros.rate_hz': f'{settings.rate_hz:g}',
        'ngc_ros.tracker': (f'jitter_ms={noise.jitter_ms:g} drop_prob={noise.drop_prob:g} '
                            f'gaps={list(noise.gaps)} seed={noise.seed}'),
    }


def write_skeleton_bag(motion: DatasetMotion, output: str | Path, settings: StreamSettings,
                       overwrite: bool = False) -> int:
    """Write the skeleton bag of `motion`; returns the number of frames written."""
    messages = skeleton_messages(motion, settings)
    with BagWriter(output, overwrite=overwrite,
                   custom_data=provenance(motion, settings)) as writer:
        topic = settings.skeleton_topic
        writer.add_topic(topic, type_name_of(MESSAGE_KINDS[settings.message]))
        if motion.label:
            writer.add_topic(GROUND_TRUTH_TOPIC, type_name_of(String))
        for stamp, message in messages:
            writer.write(topic, stamp, message)
            if motion.label:
                writer.write(GROUND_TRUTH_TOPIC, stamp, String(data=motion.label))
    return len(messages)
