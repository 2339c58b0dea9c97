"""Offline replay: the node's pipeline over a bag, deterministic, into the node's topics."""

from __future__ import annotations

import dataclasses
from collections import defaultdict

import numpy as np
import pytest
from bag_helpers import (
    LABEL_TOPIC,
    REPO,
    SKELETON_TOPIC,
    write_ntu_checkpoint,
    write_short_walk,
)

from msg_adapters.bounds import bounds_from_message
from msg_adapters.diagnostics import array_statuses
from msg_adapters.skeleton import joints_from_pose_array
from ngc_ros.bags.message_types import serialize
from ngc_ros.bags.offline_replay import load_parameters, run_offline_replay
from ngc_ros.bags.output_comparison import predicted_motions
from ngc_ros.bags.reader import BagReader
from ngc_ros.bags.replay_summary import STAGES
from ngc_ros.bags.writer import BagWriter
from ngc_ros.cli.replay import main as replay
from ngc_ros.core.predictor_core import Frame
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.data.layouts import get_layout
from ngc_ros.pipeline.contract import (
    ACTION_SCORES_TOPIC,
    ACTION_TOPIC,
    BOUNDS_TOPIC,
    DIAGNOSTICS_TOPIC,
    MARKERS_TOPIC,
    PREDICTED_MOTION_TOPIC,
)
from ngc_ros.pipeline.outputs import PredictionOutputs
from ngc_ros.pipeline.tick import build_core

WALK = default_cmu_dir() / '131_01.bvh'
pytestmark = pytest.mark.skipif(not WALK.exists(), reason='CMU clips not present')
TAU, HORIZON, DT_S = 10, 10, 0.04


@pytest.fixture(scope='module')
def files(tmp_path_factory):
    """A tiny ntu-25 checkpoint and a 3 s jittery walk bag with ground truth, and a folder."""
    root = tmp_path_factory.mktemp('offline')
    return write_ntu_checkpoint(root / 'ntu.pt'), write_short_walk(root / 'walk'), root


@pytest.fixture(scope='module')
def params(files):
    return load_parameters(model_path=str(files[0]))


@pytest.fixture(scope='module')
def replayed(files, params):
    """(output bag, summary) of one replay of the walk bag, with the default batching."""
    _, bag, root = files
    output = root / 'first' / 'predictions'
    return output, run_offline_replay(bag, output, params, progress=False)


@pytest.fixture(scope='module')
def replayed_one_by_one(files, params):
    """(output bag, summary) of a replay of the walk bag with one tick per network call."""
    _, bag, root = files
    output = root / 'one_by_one' / 'predictions'
    return output, run_offline_replay(bag, output, params, progress=False, batch_size=1)


def _input_stamps(bag):
    return [joints_from_pose_array(m.decode()).stamp_ns
            for m in BagReader(bag).messages([SKELETON_TOPIC])]


def test_outputs_follow_the_topic_contract(files, replayed):
    output, summary = replayed
    reader = BagReader(output)
    assert {t: i.type_name for t, i in reader.topics.items()} == {
        PREDICTED_MOTION_TOPIC: 'trajectory_msgs/msg/MultiDOFJointTrajectory',
        BOUNDS_TOPIC: 'std_msgs/msg/Float32MultiArray',
        ACTION_TOPIC: 'std_msgs/msg/String',
        ACTION_SCORES_TOPIC: 'std_msgs/msg/Float32MultiArray',
        MARKERS_TOPIC: 'visualization_msgs/msg/MarkerArray',
        DIAGNOSTICS_TOPIC: 'diagnostic_msgs/msg/DiagnosticArray',
    }
    stamps = _input_stamps(files[1])
    motions = predicted_motions(reader)
    # One prediction per input frame once tau frames span the window ((tau - 1) * dt).
    filled = [s for s in stamps if s - stamps[0] >= (TAU - 1) * DT_S * 1e9]
    assert sorted(motions) == filled and summary.ticks == len(filled)
    motion = motions[filled[0]]
    assert motion.joint_names == get_layout('ntu-25').joint_names
    assert motion.future.shape == (HORIZON, 25, 3) and motion.dt_s == pytest.approx(DT_S)
    assert motion.frame_id == 'world'
    labels = [m.decode().data for m in reader.messages([ACTION_TOPIC])]
    assert len(labels) == len(filled) and set(labels) <= {'walk', 'hop', 'jump'}
    scores = next(reader.messages([ACTION_SCORES_TOPIC])).decode()
    assert scores.layout.dim[0].label == 'class' and sum(scores.data) == pytest.approx(1, 1e-5)
    # Each trajectory's bounds, logged at its bag time, paired by its stamp.
    bounds = [(m.log_time_ns, bounds_from_message(m.decode()))
              for m in reader.messages([BOUNDS_TOPIC])]
    assert [t for t, _ in bounds] == [b.stamp_ns for _, b in bounds] == filled
    assert all(b.radii.shape == (HORIZON, 25) and (b.radii > 0).all() for _, b in bounds)
    # Outputs are logged at the bag time of the frame they answer.
    assert [m.log_time_ns for m in reader.messages([PREDICTED_MOTION_TOPIC])] == filled
    reports = [array_statuses(m.decode()) for m in reader.messages([DIAGNOSTICS_TOPIC])]
    assert len(reports) == int((stamps[-1] - stamps[0]) / 1e9)  # 1 Hz on bag time
    assert reports[-1][1][0].values['inference_latency_p50_ms'] == 'n/a'  # no wall clock
    assert reader.topics[ACTION_TOPIC].offered_qos[0]['reliability'] == 'reliable'


def test_replay_is_byte_identical(files, params, replayed):
    output, _ = replayed
    again = files[2] / 'second' / 'predictions'
    run_offline_replay(files[1], again, params, progress=False)
    for name in ('metadata.yaml', 'predictions_0.mcap'):
        assert (again / name).read_bytes() == (output / name).read_bytes()


def test_the_rep155_preset_writes_the_same_messages_in_body_0s_namespace(files, params,
                                                                         replayed):
    output, _ = replayed
    renamed = files[2] / 'rep155' / 'predictions'
    run_offline_replay(files[1], renamed, dataclasses.replace(params, topic_preset='rep155'),
                       progress=False)
    default, rep155 = BagReader(output), BagReader(renamed)
    outputs = (PREDICTED_MOTION_TOPIC, BOUNDS_TOPIC, ACTION_TOPIC, ACTION_SCORES_TOPIC,
               MARKERS_TOPIC)
    assert set(default.topics) == {DIAGNOSTICS_TOPIC, *outputs}
    assert set(rep155.topics) == {DIAGNOSTICS_TOPIC, *(
        f'/humans/bodies/b0/{name}' for name in ('predicted_motion', 'predicted_motion/bounds',
                                                 'action', 'action/scores',
                                                 'predicted_motion/markers'))}
    for topic in outputs:
        named = topic.replace('/human/', '/humans/bodies/b0/')
        assert [m.data for m in rep155.messages([named])] == \
            [m.data for m in default.messages([topic])], topic


@pytest.fixture(scope='module')
def core_predictions(files, params):
    """The predictions of a core built from the same parameters, fed the bag frame by frame."""
    with compute_threads(1):
        core = build_core(params)
        predictions = []
        for message in BagReader(files[1]).messages([SKELETON_TOPIC]):
            read = joints_from_pose_array(message.decode())
            core.push(0, Frame(read.stamp_ns, read.joints, read.frame_id))
            prediction = core.step(0)
            if prediction is not None:
                predictions.append(prediction)
    return predictions


def test_predictions_are_those_of_the_core(core_predictions, replayed_one_by_one):
    """Feeding the bag's frames to a core built from the same parameters gives the same."""
    expected = {prediction.stamp_ns: prediction.future for prediction in core_predictions}
    written = predicted_motions(BagReader(replayed_one_by_one[0]))
    assert written.keys() == expected.keys()
    for stamp, future in expected.items():
        np.testing.assert_allclose(written[stamp].future, future, rtol=0, atol=1e-12)


def test_messages_are_those_the_node_publishes(core_predictions, params, replayed_one_by_one):
    """Byte for byte, each output topic holds the node's messages of the core's predictions."""
    outputs = PredictionOutputs.from_parameters(params, get_layout('ntu-25').edges())
    expected = defaultdict(list)
    for prediction in core_predictions:
        for topic, _, payload in outputs.messages(prediction):
            expected[topic].append(payload if isinstance(payload, bytes) else serialize(payload))
    reader = BagReader(replayed_one_by_one[0])
    assert sorted(expected) == sorted(set(reader.topics) - {DIAGNOSTICS_TOPIC})
    for topic, payloads in expected.items():
        assert [message.data for message in reader.messages([topic])] == payloads


def test_summary_reports_the_run(replayed, capsys, files, params):
    run_offline_replay(files[1], files[2] / 'printed', params, progress=False)
    out = capsys.readouterr().out
    assert 'frames/s' in out and 'x real time' in out
    assert 'action timeline, body 0' in out and 'ground truth:' in out
    assert 'agreement with ground truth' in out
    assert 'horizon ms       80     160     320     400' in out  # the paper's horizons
    summary = replayed[1]
    assert summary.error_counts[0] > 0 and np.all(np.isfinite(summary.error_m))
    assert summary.error_m[-1] > summary.error_m[0]  # further ahead, further off


def test_every_input_fault_is_counted(files, params, capsys):
    summary = run_offline_replay(REPO / 'bags' / 'bad_input', files[2] / 'bad', params,
                                 progress=False)
    # The stamp 0.1 s backwards and the repeated stamp are within max_gap_s (0.5 s):
    # dropped and counted, not resets (the stamp disorder policy). The other frame_id
    # resets twice (to it and back), the 1.5 s gap once.
    assert dict(summary.rejected) == {'non_finite': 2, 'joint_count': 1, 'empty': 1,
                                      'absurd': 1, 'stamp_zero': 1, 'stamp_late': 1,
                                      'stamp_repeat': 1}
    assert dict(summary.resets) == {'frame_id_changed': 2, 'gap': 1}
    motions = predicted_motions(BagReader(files[2] / 'bad'))
    assert all(np.isfinite(m.future).all() for m in motions.values())


def test_two_bodies_publish_per_body_topics(files, params, capsys):
    body_params = dataclasses.replace(params, input_type='body_markers',
                                      input_topic='/body_tracking_data', input_layout='ntu-25')
    run_offline_replay(REPO / 'bags' / 'two_bodies', files[2] / 'two', body_params,
                       progress=False)
    topics = BagReader(files[2] / 'two').topics
    assert PREDICTED_MOTION_TOPIC in topics and f'{PREDICTED_MOTION_TOPIC}/body_1' in topics
    assert 'action timeline, body 1' in capsys.readouterr().out


def test_truncated_input_keeps_the_results_so_far(files, capsys):
    chunked = files[2] / 'chunked.mcap'
    with BagWriter(chunked, chunk_bytes=16 * 1024) as writer:  # chunks to lose a third of
        for message in BagReader(files[1]).messages():
            writer.add_topic(message.topic, message.type_name)
            writer.write(message.topic, message.log_time_ns, message.data)
    cut = files[2] / 'cut.mcap'
    cut.write_bytes(chunked.read_bytes()[:chunked.stat().st_size * 2 // 3])
    output = files[2] / 'from_cut'
    code = replay([str(cut), '--output', str(output), '--model', str(files[0]),
                   '--no-progress'])
    err = capsys.readouterr().err
    assert code == 4 and 'truncated' in err and 'Traceback' not in err
    assert 0 < len(predicted_motions(BagReader(output))) < len(_input_stamps(files[1]))


def _copy_with(source, target, skeleton_index: int, payload: bytes | None):
    """Copy bag `source` to `target`, one skeleton message's payload replaced by `payload`.

    `payload` None drops that message instead.
    """
    skeletons = 0
    with BagWriter(target) as writer:
        for message in BagReader(source).messages():
            data = message.data
            if message.topic == SKELETON_TOPIC:
                data = payload if skeletons == skeleton_index else data
                skeletons += 1
            if data is not None:
                writer.add_topic(message.topic, message.type_name)
                writer.write(message.topic, message.log_time_ns, data)
    return target


def test_undecodable_message_is_counted_and_skipped(files, params, replayed, capsys):
    """A garbled payload costs that one frame, counted as the node counts it."""
    _, bag, root = files
    garbled = _copy_with(bag, root / 'garbled', 20, b'\xff' * 64)
    without = _copy_with(bag, root / 'without', 20, None)
    summary = run_offline_replay(garbled, root / 'from_garbled', params, progress=False)
    err = capsys.readouterr().err
    run_offline_replay(without, root / 'from_without', params, progress=False)
    assert summary.undecodable == 1
    assert summary.frames == len(_input_stamps(bag))  # received, as the node counts it
    assert summary.ticks == replayed[1].ticks - 1
    assert err.count('warning: skipped a message: message on /human/skeleton at ') == 1
    assert 'is not a valid geometry_msgs/msg/PoseArray' in err

    def outputs(name):
        reader = BagReader(root / name)
        return [(m.topic, m.log_time_ns, m.data) for m in reader.messages()
                if m.topic != DIAGNOSTICS_TOPIC]
    assert outputs('from_garbled') == outputs('from_without')

    def last_report(name):
        reports = BagReader(root / name).messages([DIAGNOSTICS_TOPIC])
        return [array_statuses(m.decode())[1][0].values for m in reports][-1]
    garbled_report, without_report = last_report('from_garbled'), last_report('from_without')
    assert (int(garbled_report['undecodable_messages']),
            int(without_report['undecodable_messages'])) == (1, 0)
    assert int(garbled_report['messages_received']) == \
        int(without_report['messages_received']) + 1


def _replay_error(files, capsys, bag, *options):
    code = replay([str(bag), '--output', str(files[2] / 'never'), '--no-progress', *options])
    assert not (files[2] / 'never').exists()
    return code, capsys.readouterr().err


def test_bag_without_a_skeleton_topic(files, capsys):
    code, err = _replay_error(files, capsys, REPO / 'bags' / 'two_bodies', '--model',
                              str(files[0]))
    assert code == 5
    assert "no topic '/human/skeleton'" in err and '/body_tracking_data' in err


def test_skeleton_topic_of_the_wrong_type(files, capsys, tmp_path):
    params_file = tmp_path / 'params.yaml'
    params_file.write_text(f'predictor:\n  ros__parameters:\n    input_topic: {LABEL_TOPIC}\n')
    code, err = _replay_error(files, capsys, files[1], '--model', str(files[0]),
                              '--params-file', str(params_file))
    assert code == 5 and 'has type std_msgs/msg/String, expected' in err


@pytest.mark.parametrize(('yaml_text', 'message'), [
    ('predictor:\n  ros__parameters:\n    no_such_thing: 1\n', "unknown parameters ['no_such"),
    ('predictor:\n  ros__parameters:\n    max_gap_s: 1\n', 'max_gap_s must be of type float'),
    ('predictor:\n  ros__parameters:\n    max_gap_s: -1.0\n',
     'max_gap_s must be in [0.002, 3600] s (got -1.0)'),
    ('/**:\n  ros__parameters:\n    tau: 7\n', 'tau'),
    ('predictor:\n  ros__parameters:\n    torch_threads: 2\n    inference_threads: 3\n',
     'torch_threads (deprecated) and inference_threads disagree'),
])
def test_unusable_parameters(files, capsys, tmp_path, yaml_text, message):
    params_file = tmp_path / 'params.yaml'
    params_file.write_text(yaml_text)
    code, err = _replay_error(files, capsys, files[1], '--model', str(files[0]),
                              '--params-file', str(params_file))
    assert code == 6 and message in err and 'Traceback' not in err


def test_deprecated_torch_threads_sets_inference_threads_and_warns(tmp_path, capsys):
    params_file = tmp_path / 'params.yaml'
    params_file.write_text('predictor:\n  ros__parameters:\n    torch_threads: 2\n')
    assert load_parameters(params_file).inference_threads == 2
    assert 'warning: parameter torch_threads is deprecated' in capsys.readouterr().err


def test_missing_checkpoint(files, capsys, tmp_path):
    code, err = _replay_error(files, capsys, files[1], '--model', str(tmp_path / 'none.pt'))
    assert code == 6 and 'none.pt' in err


def test_the_message_work_is_timed_by_stage(replayed):
    """Every stage ran and took time; together they fit in the loop beside the network."""
    summary = replayed[1]
    assert set(summary.stage_s) == set(STAGES)
    assert all(seconds > 0 for seconds in summary.stage_s.values())
    assert sum(summary.stage_s.values()) + summary.network_s <= summary.wall_s
