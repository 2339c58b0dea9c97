"""Predicted motions read from an output bag's bytes; damage is a clear error."""
import numpy as np
import pytest

from msg_adapters.trajectory import trajectory_cdr
from ngc_ros.bags.errors import BagFormatError
from ngc_ros.bags.output_comparison import compare_predictions, predicted_motions
from ngc_ros.bags.reader import BagReader
from ngc_ros.bags.writer import BagWriter
from ngc_ros.pipeline.contract import PREDICTED_MOTION_TOPIC

TYPE = 'trajectory_msgs/msg/MultiDOFJointTrajectory'
NAMES = ('a', 'b')


def _bag(path, payloads):
    with BagWriter(path) as writer:
        writer.add_topic(PREDICTED_MOTION_TOPIC, TYPE)
        for k, payload in enumerate(payloads):
            writer.write(PREDICTED_MOTION_TOPIC, 1_000 + k, payload)
    return BagReader(path)


def test_motions_by_stamp_and_their_largest_difference(tmp_path):
    futures = [np.full((3, 2, 3), float(k)) for k in range(3)]
    first = _bag(tmp_path / 'first', [trajectory_cdr(f, 10 + k, 'w', NAMES, 0.04)
                                      for k, f in enumerate(futures)])
    motions = predicted_motions(first)
    assert sorted(motions) == [10, 11, 12]
    np.testing.assert_array_equal(motions[12].future, futures[2])
    shifted = _bag(tmp_path / 'second', [trajectory_cdr(futures[1] + 0.25, 11, 'w', NAMES, 0.04)])
    comparison = compare_predictions(first, shifted)
    assert (comparison.matched, comparison.only_first, comparison.only_second) == (1, 2, 0)
    assert comparison.max_abs_diff_m == pytest.approx(0.25)


def test_a_payload_that_is_no_trajectory_is_a_format_error(tmp_path):
    good = trajectory_cdr(np.zeros((2, 2, 3)), 10, 'w', NAMES, 0.04)
    reader = _bag(tmp_path / 'bad', [good, good[:-6]])
    with pytest.raises(BagFormatError, match='not a trajectory'):
        predicted_motions(reader)
