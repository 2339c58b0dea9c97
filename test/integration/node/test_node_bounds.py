"""The prediction bounds over real DDS: the predictor as its own process publishes, per
tick, the bounds message paired with its trajectory by the stamp in its layout, the
radii the core computes for the same frames, the spheres on the markers and the running
coverage in /diagnostics.

The node is the installed ``predictor`` on the tiny checkpoint of ``node_helpers``, with
made-up calibrated radii (``model_helpers.bound_table``); its topics move under a prefix
of this module's own.
"""
from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import PoseArray
from node_helpers import (
    HORIZON,
    PERIOD_S,
    SENSOR_FRAME,
    TAU,
    NodeProcess,
    PosePlayer,
    Probe,
    make_checkpoint,
    pose_parameters,
    skeleton,
)
from rclpy.qos import QoSProfile
from std_msgs.msg import Float32MultiArray
from visualization_msgs.msg import Marker

from msg_adapters.bounds import bounds_from_message
from msg_adapters.stamps import header_fields
from ngc_ros.core.predictor_core import CoreConfig, Frame, PredictorCore
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.contract import BOUNDS_TOPIC

PREFIX = '/bounds_test'
TICKS = 40


@pytest.fixture(scope='module')
def bounded_model(tmp_path_factory):
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'ntu.pt', 'ntu-25', bounds=True)


def test_each_trajectory_has_its_bounds_as_the_core_computes_them(
        ros_context, bounded_model, tmp_path):
    probe = Probe(ros_context, PoseArray, input_reliable=True, prefix=PREFIX)
    bounds = []
    probe.node.create_subscription(Float32MultiArray, PREFIX + BOUNDS_TOPIC, bounds.append,
                                   QoSProfile(depth=1000))
    node = NodeProcess(tmp_path, pose_parameters(
        bounded_model, bounds_topic=PREFIX + BOUNDS_TOPIC, **probe.topic_parameters))
    core = PredictorCore(ModelRunner.from_checkpoint(bounded_model), CoreConfig())
    try:
        probe.connect(node, ('motion', 'markers', 'diagnostics'), start_up_s=60.0)
        probe.spin_until(lambda: probe.node.count_publishers(PREFIX + BOUNDS_TOPIC) >= 1,
                         'a publisher on the bounds topic')
        player = PosePlayer(probe, 25)
        expected = []
        for _ in range(TAU + TICKS):
            stamp = player.good()
            core.push(0, Frame(stamp, skeleton(25, stamp), SENSOR_FRAME))
            prediction = core.step(0)
            if prediction is not None:    # wait for each output: the node skips no frame
                expected.append(prediction)
                probe.spin_until(lambda s=stamp: s in probe.trajectory_stamps(), f'output {stamp}')
        probe.spin_until(lambda: len(bounds) >= len(expected) and len(
            probe.messages['markers']) >= len(expected), 'the bounds and markers of every tick')
        # The worker reports between ticks: of two reports after the last output, the
        # second was made after its tick (DDS may deliver the first late).
        seen = len(probe.statuses())
        probe.spin_until(lambda: len(probe.statuses()) >= seen + 2, 'two reports after it')
        values = probe.statuses()[-1]
    finally:
        probe.close()
        exit_code = node.stop()
    assert exit_code == 0, node.log()
    assert len(expected) == TICKS + 1
    paired = {bounds_from_message(msg).stamp_ns: bounds_from_message(msg) for msg in bounds}
    assert sorted(paired) == probe.trajectory_stamps() == [p.stamp_ns for p in expected]
    for want, markers in zip(expected, probe.messages['markers'], strict=True):
        got = paired[want.stamp_ns]
        assert got.radii.shape == (HORIZON, 25)
        np.testing.assert_array_equal(got.radii, want.bounds.astype(np.float32))
        spheres = [m for m in markers.markers if m.type == Marker.SPHERE]
        assert len(spheres) == 25
        assert {header_fields(m.header) for m in spheres} == {(want.stamp_ns, SENSOR_FRAME)}
        np.testing.assert_allclose([m.scale.x for m in spheres], 2 * want.bounds[-1],
                                   rtol=1e-12)
    assert not np.allclose(expected[-1].bounds, expected[0].bounds)     # kept online
    assert int(values['messages_received']) == probe.published
    assert values['bound_coverage_target'] == '0.9'
    for k in range(HORIZON):
        ms = round(1000 * PERIOD_S * (k + 1))
        covered = 1 - core.stats.bound_missed[k] / core.stats.bound_scored[k]
        assert values[f'bound_coverage_{ms}ms'] == f'{covered:.3f}'
