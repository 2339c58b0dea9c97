"""The bags shipped in `bags/`, made from the real CMU clips in `shared/data/cmu`.

* `demo_walk`: CMU 131_01 (start, walk, stop) in the ntu-25 layout on /human/skeleton at
  30 Hz, with the imperfections of a real tracker (stamp jitter, dropped frames, a 0.8 s
  loss of the person) and the ground-truth label.
* `two_bodies`: two people in the body-tracking MarkerArray convention on
  /body_tracking_data (marker id = body_id * 100 + joint index, ntu-25): body 0 walks
  (131_01), body 1 hops (131_03) 1.5 m to its left and enters the view after a second.
* `bad_input`: 131_03 on /human/skeleton with every kind of input fault the node must
  survive: non-finite joints, wrong joint counts, an empty frame, an absurd coordinate,
  a zero stamp, stamps that go backwards or repeat, a change of frame_id and a gap.

Everything is drawn from fixed seeds and a fixed start time: `make_bundled_bags` always
writes the same bytes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

from msg_adapters.skeleton import joints_from_pose_array, pose_array_from_joints
from ngc_ros.bags.dataset_motion import DatasetMotion, load_motion
from ngc_ros.bags.skeleton_bag import (
    StreamSettings,
    provenance,
    skeleton_messages,
    write_skeleton_bag,
)
from ngc_ros.bags.writer import BagWriter
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.data.tracker_stream import TrackerImperfections
from ngc_ros.pipeline.contract import SKELETON_TOPIC

LAYOUT = 'ntu-25'
RATE_HZ = 30.0
DEMO_TRACKER = TrackerImperfections(jitter_ms=3.0, drop_prob=0.02, gaps=((4.0, 0.8),), seed=7)
SECOND_BODY_OFFSET_M = np.array([0.0, 1.5, 0.0])
SECOND_BODY_ENTERS_S = 1.0


def _clip(cmu_dir: Path, name: str) -> DatasetMotion:
    return load_motion(cmu_dir / f'{name}.bvh', 'bvh', LAYOUT)


def make_demo_walk(cmu_dir: Path, output: Path) -> int:
    """The demo bag; returns its frame count."""
    settings = StreamSettings(rate_hz=RATE_HZ, imperfections=DEMO_TRACKER)
    return write_skeleton_bag(_clip(cmu_dir, '131_01'), output, settings, overwrite=True)


def make_two_bodies(cmu_dir: Path, output: Path) -> int:
    """The two-person body-tracking bag; returns its frame count."""
    walk, hop = _clip(cmu_dir, '131_01'), _clip(cmu_dir, '131_03')
    frames = min(len(walk.positions), len(hop.positions))
    second = hop.positions[:frames, 0] + SECOND_BODY_OFFSET_M
    second[:int(SECOND_BODY_ENTERS_S * hop.fps)] = np.nan  # not in view yet
    both = DatasetMotion(np.stack([walk.positions[:frames, 0], second], axis=1), walk.fps,
                         LAYOUT, None, walk.source)
    settings = StreamSettings(rate_hz=RATE_HZ, message='body_markers',
                              imperfections=TrackerImperfections(jitter_ms=3.0, seed=11))
    return write_skeleton_bag(both, output, settings, overwrite=True)


# Faults of the bad-input bag by frame index: a description, and the new (joints, stamp,
# frame_id) of the frame from its own and the previous frame's stamp.
Fault = Callable[[np.ndarray, int, str, int], tuple[np.ndarray, int, str]]


def _nan_joint(joints: np.ndarray, stamp: int, frame: str, _: int
               ) -> tuple[np.ndarray, int, str]:
    joints = joints.copy()
    joints[3] = np.nan
    return joints, stamp, frame


BAD_INPUT_FAULTS: dict[int, tuple[str, Fault]] = {
    30: ('non-finite joint', _nan_joint),
    31: ('non-finite joint', _nan_joint),
    45: ('24 joints instead of 25', lambda j, s, f, p: (j[:-1], s, f)),
    46: ('no joints at all', lambda j, s, f, p: (j[:0], s, f)),
    60: ('a coordinate of 1 km', lambda j, s, f, p: (j + [1000.0, 0.0, 0.0], s, f)),
    75: ('zero stamp', lambda j, s, f, p: (j, 0, f)),
    90: ('stamp 0.1 s before the previous frame', lambda j, s, f, p: (j, p - 10**8, f)),
    105: ("the previous frame's stamp again", lambda j, s, f, p: (j, p, f)),
    120: ('another frame_id', lambda j, s, f, p: (j, s, 'other_camera')),
}
BAD_INPUT_GAP_S = (5.0, 1.5)


def make_bad_input(cmu_dir: Path, output: Path) -> int:
    """The bag of faulty input; returns its frame count."""
    motion = _clip(cmu_dir, '131_03')
    settings = StreamSettings(rate_hz=RATE_HZ, imperfections=TrackerImperfections(
        gaps=(BAD_INPUT_GAP_S,)))
    motion = replace(motion, label=None)
    messages = skeleton_messages(motion, settings)
    with BagWriter(output, overwrite=True, custom_data={
            **provenance(motion, settings),
            'ngc_ros.faults': '; '.join(f'frame {i}: {what}'
                                        for i, (what, _) in BAD_INPUT_FAULTS.items())}) as writer:
        writer.add_topic(SKELETON_TOPIC, 'geometry_msgs/msg/PoseArray')
        previous_stamp = 0
        for index, (log_ns, message) in enumerate(messages):
            read = joints_from_pose_array(message)
            joints, stamp, frame = read.joints, read.stamp_ns, read.frame_id
            if index in BAD_INPUT_FAULTS:
                joints, stamp, frame = BAD_INPUT_FAULTS[index][1](joints, stamp, frame,
                                                                  previous_stamp)
                message = pose_array_from_joints(joints, stamp, frame)
            writer.write(SKELETON_TOPIC, log_ns, message)
            previous_stamp = stamp
    return len(messages)


BUNDLED_BAGS: dict[str, Callable[[Path, Path], int]] = {
    'demo_walk': make_demo_walk,
    'two_bodies': make_two_bodies,
    'bad_input': make_bad_input,
}


def make_bundled_bags(output_dir: Path, cmu_dir: Path | None = None) -> dict[str, int]:
    """(Re)write every bundled bag into `output_dir`; frame counts by bag name."""
    cmu_dir = cmu_dir or default_cmu_dir()
    return {name: make(cmu_dir, output_dir / name) for name, make in BUNDLED_BAGS.items()}
