"""The bundled bags: regenerable byte for byte, small, and what their README says."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from bag_helpers import REPO, SKELETON_TOPIC

from msg_adapters.body_tracking import bodies_from_marker_array
from ngc_ros.bags.dataset_bags import BODY_TRACKING_TOPIC, BUNDLED_BAGS, make_bundled_bags
from ngc_ros.bags.reader import BagReader
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.pipeline.contract import GROUND_TRUTH_TOPIC, NODE_OUTPUT_TOPICS
from ngc_ros.pipeline.parameters import PredictorParameters

SHIPPED = REPO / 'bags'
MAX_BYTES = 5 * 2**20


@pytest.mark.skipif(not default_cmu_dir().exists(), reason='CMU clips not present')
def test_regenerating_gives_the_shipped_bytes(tmp_path):
    make_bundled_bags(tmp_path)
    for name in BUNDLED_BAGS:
        shipped = sorted(p.name for p in (SHIPPED / name).iterdir())
        assert sorted(p.name for p in (tmp_path / name).iterdir()) == shipped
        for file in shipped:
            assert (tmp_path / name / file).read_bytes() == (SHIPPED / name / file).read_bytes()


@pytest.mark.parametrize('name', list(BUNDLED_BAGS))
def test_each_bag_is_small(name):
    assert sum(f.stat().st_size for f in (SHIPPED / name).iterdir()) < MAX_BYTES


def test_demo_bag_is_a_jittery_30_hz_stream_with_a_gap():
    reader = BagReader(SHIPPED / 'demo_walk')
    stamps = np.array([m.log_time_ns for m in reader.messages([SKELETON_TOPIC])]) / 1e9
    periods = np.diff(stamps)
    assert np.median(periods) == pytest.approx(1 / 30, abs=0.002)
    assert periods.std() > 0.002 and periods.max() > 0.7  # jitter, and the 0.8 s gap
    # The person stands, walks, stops: ground truth says so (ngc_ros.data.motion_segments).
    truth = [m.decode().data for m in reader.messages([GROUND_TRUTH_TOPIC])]
    changes = [a for a, b in zip(truth, [None] + truth[:-1], strict=True) if a != b]
    assert changes == ['still', 'walk', 'still'] and truth.count('walk') > len(truth) / 2


def test_two_bodies_follow_the_body_tracking_convention():
    reader = BagReader(SHIPPED / 'two_bodies')
    counts = [sorted(bodies_from_marker_array(m.decode(), 25).bodies)
              for m in reader.messages([BODY_TRACKING_TOPIC])]
    assert counts[0] == [0] and counts[-1] == [0, 1]  # body 1 enters later
    first_pair = next(m.decode() for m in reader.messages([BODY_TRACKING_TOPIC])
                      if len(m.decode().markers) == 50)
    assert sorted(marker.id for marker in first_pair.markers) == (
        list(range(25)) + list(range(100, 125)))


def test_tool_topics_are_the_node_defaults():
    defaults = PredictorParameters()
    names = {f.name for f in dataclasses.fields(defaults) if f.name.endswith('_topic')}
    outputs = {getattr(defaults, n) for n in names} - {defaults.input_topic}
    assert set(NODE_OUTPUT_TOPICS) == outputs
    assert defaults.input_topic == SKELETON_TOPIC
