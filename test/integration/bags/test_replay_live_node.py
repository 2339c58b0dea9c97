"""A bag played to the live predictor node gives the predictions (and their bounds) the
offline replay gives."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from bag_helpers import REPO, write_ntu_checkpoint, write_short_walk

from msg_adapters.bounds import bounds_from_message
from ngc_ros.bags.live import NodeProcess, PlaybackSettings, play_live
from ngc_ros.bags.offline_replay import load_parameters, run_offline_replay
from ngc_ros.bags.output_comparison import compare_predictions, predicted_motions
from ngc_ros.bags.reader import BagReader
from ngc_ros.bags.writer import BagWriter
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.pipeline.contract import BOUNDS_TOPIC, NODE_OUTPUT_TOPICS

PARAMS_FILE = REPO / 'params' / 'predictor.yaml'
#: Of the offline predictions' stamps, the share the live node must match: a node that
#: falls behind skips frames (latest wins), and on a loaded 2-core machine it has skipped
#: 10 of 77 ticks (a third of a second) while running the whole suite (session 22).
MIN_MATCHED_SHARE = 0.75


@pytest.mark.slow
@pytest.mark.skipif(not default_cmu_dir().exists(), reason='CMU clips not present')
def test_live_node_and_offline_replay_agree(tmp_path, capsys):
    checkpoint = write_ntu_checkpoint(tmp_path / 'ntu.pt')
    bag = write_short_walk(tmp_path / 'walk')
    live = tmp_path / 'live'
    # A deep input queue: on a loaded 2-core machine the node may stall for a moment,
    # and best-effort frames lost from a short queue would change its buffer. No online
    # blend: it learns from the ticks it ran, and a node that skipped a tick (latest wins)
    # weighs the network differently from then on; the buffer and network must agree. No
    # bound adaptation for the same reason (a node that skipped its first ticks, as a
    # loaded machine made it once, shares no tick history with the replay): here the
    # bounds' topic, message and pairing; their adaptation is the same core in both
    # (bit for bit: test/unit/core/test_core_bounds.py).
    overrides = {'model_path': str(checkpoint), 'input_layout': 'ntu-25',
                 'use_sim_time': 'true', 'qos_depth': '1000', 'online_blend': 'false',
                 'bound_adaptation_rate': '0.0', 'bound_pooled_rate': '0.0'}
    with NodeProcess(PARAMS_FILE, overrides, tmp_path / 'node.log') as node:
        with BagWriter(live) as writer:
            result = play_live(BagReader(bag), PlaybackSettings(wait_s=60, linger_s=2),
                               writer, NODE_OUTPUT_TOPICS, partner_alive=node.alive)
        assert node.alive(), node.log_tail()
    assert not result.not_ready, node.log_tail()
    params = dataclasses.replace(load_parameters(PARAMS_FILE, str(checkpoint)),
                                 input_layout='ntu-25', online_blend=False,
                                 bound_adaptation_rate=0.0, bound_pooled_rate=0.0)
    run_offline_replay(bag, tmp_path / 'offline', params, progress=False, batch_size=1)
    comparison = compare_predictions(BagReader(live), BagReader(tmp_path / 'offline'))
    offline_ticks = len(predicted_motions(BagReader(tmp_path / 'offline')))
    # The node answers (nearly) every tick: it would only skip frames (latest wins) if it
    # fell behind. Whatever it predicted is what the replay, one tick per network call,
    # predicted for the same frame, bit for bit (same buffer, same batch-1 arithmetic).
    assert comparison.only_first == 0
    assert MIN_MATCHED_SHARE * offline_ticks <= comparison.matched <= offline_ticks, \
        comparison.describe()
    assert comparison.max_abs_diff_m == 0.0
    assert set(result.recorded) == set(NODE_OUTPUT_TOPICS)
    # Every tick the node answered carries the bounds the replay computed for that stamp.
    live_bounds, offline_bounds = (
        {b.stamp_ns: b.radii for b in map(bounds_from_message, (
            m.decode() for m in BagReader(bag_dir).messages([BOUNDS_TOPIC])))}
        for bag_dir in (live, tmp_path / 'offline'))
    assert sorted(offline_bounds) == sorted(predicted_motions(BagReader(tmp_path / 'offline')))
    assert sorted(live_bounds) == sorted(predicted_motions(BagReader(live)))
    assert set(live_bounds) <= set(offline_bounds)
    for stamp in live_bounds:
        np.testing.assert_array_equal(live_bounds[stamp], offline_bounds[stamp])
