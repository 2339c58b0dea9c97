"""The node started with each input layout (and frame convention) on a short DDS stream.

For every registered layout a PredictorNode on an NTU-25 model is started in this process
with ``input_layout`` set, fed PoseArrays of that tracker's joint count over DDS, and its
last trajectory must be the core's prediction for the same frames: named and shaped as the
model's joints, the tracker's joints mapped (copied or synthesised) on the way.
"""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from geometry_msgs.msg import PoseArray
from node_helpers import (
    HORIZON,
    PERIOD_NS,
    TAU,
    PosePlayer,
    Probe,
    make_checkpoint,
    node_running_here,
    pose_parameters,
    skeleton,
)

from msg_adapters.trajectory import motion_from_trajectory
from ngc_ros.core.predictor_core import CoreConfig, Frame, PredictorCore
from ngc_ros.data.layouts import LAYOUTS, get_layout
from ngc_ros.model.runner import ModelRunner

CASES = [(name, 'z', 'right') for name in sorted(LAYOUTS)] + [
    ('blazepose-33', '-y', 'right'),   # MediaPipe world landmarks: the image's axes
    ('zed-38', 'z', 'left'),           # ZED in COORDINATE_SYSTEM LEFT_HANDED_Z_UP (Unreal)
]


@pytest.fixture(scope='module')
def ntu_model(tmp_path_factory):
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'ntu.pt', 'ntu-25')


@pytest.fixture
def layout_node(request, ros_context, ntu_model, tmp_path):
    """A PredictorNode with the case's input layout and frame convention, on topics of its
    own, and the probe that talks to it."""
    layout, up_axis, handedness = request.param
    probe = Probe(ros_context, PoseArray, input_reliable=True,
                  prefix=f'/layouts_{layout.replace("-", "_")}_{up_axis[-1]}_{handedness}')
    params_file = tmp_path / 'predictor.yaml'
    params_file.write_text(yaml.safe_dump({'predictor': {'ros__parameters': {
        **pose_parameters(ntu_model, input_layout=layout, up_axis=up_axis,
                          handedness=handedness), **probe.topic_parameters,
        # The mapping is compared with one core step: no history-dependent online blend.
        'online_blend': False}}}))
    try:
        with node_running_here(params_file):
            yield request.param, probe
    finally:
        probe.close()


@pytest.mark.parametrize('layout_node', CASES, indirect=True,
                         ids=[f'{layout}-{up}-{hand}' for layout, up, hand in CASES])
def test_the_node_predicts_the_model_joints_from_each_tracker(capfd, layout_node, ntu_model):
    (layout, up_axis, handedness), probe = layout_node
    joint_count = get_layout(layout).num_joints
    core = PredictorCore(ModelRunner.from_checkpoint(ntu_model), CoreConfig(
        input_layout=layout, up_axis=up_axis, handedness=handedness, online_blend=False))
    started = capfd.readouterr().err   # the start-up line says what the node makes
    assert f'({layout}, up {up_axis}, {handedness}-handed' in started, started
    made = core.synthesised_joints
    assert (f'synthesised: {", ".join(made)}' in started) if made else (
        'synthesised' not in started)
    probe.spin_until(lambda: probe.input.get_subscription_count() >= 1 and all(
        s.get_publisher_count() >= 1 for s in probe.subscriptions.values()),
        f'the node on {layout} to connect')
    player = PosePlayer(probe, joint_count)
    for frame in range(TAU + 2):
        stamp = player.good()
        core.push(0, Frame(stamp, skeleton(joint_count, stamp), player.frame_id))
        if frame == 0:   # matched both ways: the node has counted the first frame
            probe.settled_diagnostics()
    probe.spin_until(lambda: stamp in probe.trajectory_stamps(), f'the output of {stamp}')
    motion = motion_from_trajectory(probe.messages['motion'][-1])
    assert motion.joint_names == get_layout('ntu-25').joint_names
    assert motion.future.shape == (HORIZON, 25, 3)
    np.testing.assert_allclose(motion.future, core.step(0).future, atol=1e-5)
    if joint_count != 25:   # a frame of the model's own 25 joints is not this tracker's
        wrong = stamp + PERIOD_NS // 2
        player.send(skeleton(25, wrong), wrong)
        good = player.good()
        probe.spin_until(lambda: good in probe.trajectory_stamps(), f'the output of {good}')
        assert wrong not in probe.trajectory_stamps()
