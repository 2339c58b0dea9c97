"""Batched offline replay gives the one-by-one replay's outputs, to float32 rounding.

Each bundled bag is replayed with the embedded default model once with one tick per
network call (the live node's numbers, see test_replay_offline / test_replay_live_node)
and with batches; everything but the predicted numbers must be the same bytes, the
numbers may differ by float32 rounding only. The fast PoseArray decoding must give what
deserialising each message gives.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from bag_helpers import BUNDLED_BAGS as BAGS
from bag_helpers import REPO, SKELETON_TOPIC

from msg_adapters.cdr import CdrFormatError
from ngc_ros.bags.errors import ConfigurationError
from ngc_ros.bags.offline_replay import load_parameters, run_offline_replay
from ngc_ros.bags.output_comparison import predicted_motions
from ngc_ros.bags.reader import BagReader
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.pipeline.contract import (
    ACTION_SCORES_TOPIC,
    ACTION_TOPIC,
    DIAGNOSTICS_TOPIC,
    PREDICTED_MOTION_TOPIC,
)
from ngc_ros.pipeline.inputs import input_decoder
from ngc_ros.pipeline.tick import PredictionPipeline, build_core

#: Largest difference accepted between batched and one-by-one predictions, metres. The
#: network's outputs differ by float32 rounding (~1e-6 m) between batch sizes; the online
#: blend's factor, a ratio of sums of <network motion, true motion>, carries that
#: difference times |true motion| / |network motion| into the published future (up to
#: 2e-5 m measured on bad_input, where the tracker's faults move joints far).
TOLERANCE_M = 1e-4


def _replays(tmp_path, bag, sizes):
    params = dataclasses.replace(load_parameters(None, None), **BAGS[bag])
    out = {}
    for size in sizes:
        output = tmp_path / f'{bag}_{size}'
        summary = run_offline_replay(REPO / 'bags' / bag, output, params, progress=False,
                                     batch_size=size)
        out[size] = (BagReader(output), summary)
    return out


@pytest.mark.parametrize('bag', sorted(BAGS))
def test_batched_replay_equals_one_by_one(tmp_path, bag, capsys):
    replays = _replays(tmp_path, bag, (1, 7, 32))
    exact, exact_summary = replays[1]
    assert exact_summary.ticks > 50
    exact_motions = predicted_motions(exact)
    for size in (7, 32):
        reader, summary = replays[size]
        assert summary.ticks == exact_summary.ticks
        assert summary.timeline == exact_summary.timeline
        for field in ('frames', 'truth', 'accepted', 'rejected', 'resets'):
            assert getattr(summary, field) == getattr(exact_summary, field), field
        np.testing.assert_array_equal(summary.error_counts, exact_summary.error_counts)
        assert summary.agreement() == exact_summary.agreement()
        np.testing.assert_allclose(summary.error_m, exact_summary.error_m, atol=TOLERANCE_M)
        assert reader.topics.keys() == exact.topics.keys()
        for topic in reader.topics:
            got = list(reader.messages([topic]))
            want = list(exact.messages([topic]))
            assert [m.log_time_ns for m in got] == [m.log_time_ns for m in want]
            if topic.startswith(ACTION_TOPIC) and not topic.startswith(ACTION_SCORES_TOPIC) \
                    or topic == DIAGNOSTICS_TOPIC:
                # Labels and reports: the same bytes.
                assert [m.data for m in got] == [m.data for m in want], topic
            elif topic.startswith(ACTION_SCORES_TOPIC):
                np.testing.assert_allclose([m.decode().data for m in got],
                                           [m.decode().data for m in want], atol=1e-5, rtol=0)
        motions = predicted_motions(reader)
        assert motions.keys() == exact_motions.keys()
        worst = max(float(np.abs(motions[s].future - exact_motions[s].future).max())
                    for s in motions)
        assert worst <= TOLERANCE_M


def test_batch_size_must_be_positive(tmp_path):
    with pytest.raises(ConfigurationError, match='batch_size'):
        run_offline_replay(REPO / 'bags' / 'demo_walk', tmp_path / 'out',
                           load_parameters(None, None), progress=False, batch_size=0)


@pytest.mark.parametrize('bag', ['demo_walk', 'bad_input'])
def test_pose_arrays_read_from_bytes_equal_the_deserialised_ones(bag):
    decoder = input_decoder('pose_array', 25, 16)
    messages = list(BagReader(REPO / 'bags' / bag).messages([SKELETON_TOPIC]))
    assert len(messages) > 100
    for message in messages:
        fast, slow = decoder.decode_cdr(message.data), decoder.decode(message.decode())
        assert fast.issues == slow.issues and len(fast.frames) == len(slow.frames) == 1
        (fast_id, fast_frame), (slow_id, slow_frame) = fast.frames[0], slow.frames[0]
        assert fast_id == slow_id
        assert (fast_frame.stamp_ns, fast_frame.frame_id) == (slow_frame.stamp_ns,
                                                              slow_frame.frame_id)
        np.testing.assert_array_equal(fast_frame.joints, slow_frame.joints)
    with pytest.raises(CdrFormatError):
        decoder.decode_cdr(messages[0].data[:-1])


def test_one_tick_per_call_equals_the_live_pipeline_with_two_bodies(tmp_path):
    """Batch size 1 is the node's own tick loop, bit for bit, with several bodies per tick."""
    params = dataclasses.replace(load_parameters(None, None), **BAGS['two_bodies'])
    bag = REPO / 'bags' / 'two_bodies'
    run_offline_replay(bag, tmp_path / 'one', params, progress=False, batch_size=1)
    with compute_threads(1):
        pipeline = PredictionPipeline(build_core(params), clock=None)
        decoder = input_decoder(params.input_type, pipeline.core.input_joints,
                                params.max_bodies_per_message)
        want = {}
        for message in BagReader(bag).messages([params.input_topic]):
            for prediction in pipeline.tick([decoder.decode(message.decode())]):
                want[(prediction.body_id, prediction.stamp_ns)] = prediction.future
    reader = BagReader(tmp_path / 'one')
    got = {(body, stamp): motion.future for body, topic in ((0, PREDICTED_MOTION_TOPIC),
                                                            (1, f'{PREDICTED_MOTION_TOPIC}/body_1'))
           for stamp, motion in predicted_motions(reader, topic).items()}
    assert got.keys() == want.keys() and {body for body, _ in got} == {0, 1}
    for key, future in want.items():
        np.testing.assert_array_equal(got[key], future)
