"""Compare the predicted motion of two output bags, e.g. a live recording and a replay.

Trajectories are matched by their header stamp (the newest input frame they were made
from), so a live node that skipped frames is compared on the frames it did predict.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from msg_adapters.trajectory import PredictedMotion, motion_from_trajectory_cdr
from ngc_ros.bags.errors import BagFormatError
from ngc_ros.bags.reader import BagReader
from ngc_ros.pipeline.contract import PREDICTED_MOTION_TOPIC

TRAJECTORY_TYPE = 'trajectory_msgs/msg/MultiDOFJointTrajectory'


def predicted_motions(reader: BagReader, topic: str = PREDICTED_MOTION_TOPIC
                      ) -> dict[int, PredictedMotion]:
    """Every trajectory of `topic` by header stamp (ns), read from the bytes.

    A payload that is no trajectory of the topic contract is a `BagFormatError`.
    """
    reader.require_topic(topic, TRAJECTORY_TYPE)
    motions = {}
    for message in reader.messages([topic]):
        try:
            motion = motion_from_trajectory_cdr(message.data)
        except ValueError as err:
            raise BagFormatError(f'message on {topic} at {message.log_time_ns} ns is not a '
                                 f'trajectory of the topic contract: {err}') from None
        motions[motion.stamp_ns] = motion
    return motions


@dataclass(frozen=True)
class PredictionComparison:
    """How two sets of trajectories relate: counts and the largest coordinate difference."""

    matched: int
    only_first: int
    only_second: int
    max_abs_diff_m: float
    """Over matched stamps (0 when none matched)."""

    def describe(self) -> str:
        """One line for a report."""
        return (f'{self.matched} predictions at the same stamps, largest difference '
                f'{self.max_abs_diff_m * 1000:.3f} mm; {self.only_first} only in the first, '
                f'{self.only_second} only in the second')


def compare_predictions(first: BagReader, second: BagReader,
                        topic: str = PREDICTED_MOTION_TOPIC) -> PredictionComparison:
    """Match the trajectories of two bags by stamp and measure their difference."""
    a, b = predicted_motions(first, topic), predicted_motions(second, topic)
    common = sorted(set(a) & set(b))
    diff = max((float(np.abs(a[s].future - b[s].future).max()) for s in common), default=0.0)
    return PredictionComparison(len(common), len(set(a) - set(b)), len(set(b) - set(a)), diff)
