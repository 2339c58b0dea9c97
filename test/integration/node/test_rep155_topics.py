"""``topic_preset: rep155`` on the node process over DDS: two bodies of body-tracking markers,
each body's outputs in its ``/humans/bodies/b<k>/`` namespace from its first prediction
until the core forgets it, and ``/humans/bodies/tracked`` listing them."""

import time

from node_helpers import (
    CLASS_NAMES,
    DIAGNOSTICS_RATE_HZ,
    HORIZON,
    PERIOD_NS,
    RESULTS,
    SENSOR_FRAME,
    STARTUP_TIMEOUT_S,
    NodeProcess,
    Probe,
    make_checkpoint,
    skeleton,
)
from rclpy.qos import QoSProfile
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from msg_adapters.body_ids import body_ids_from_message
from msg_adapters.body_tracking import body_marker_array
from msg_adapters.stamps import NS_PER_S
from msg_adapters.trajectory import motion_from_trajectory

BODIES = '/humans/bodies'
OUTPUT_NAMES = {'motion': 'predicted_motion', 'action': 'action', 'scores': 'action/scores',
                'markers': 'predicted_motion/markers'}


def subscribe_rep155(probe: Probe, body_ids: tuple[str, ...]) -> None:
    """Record ``/humans/bodies/tracked`` and every output of each body in ``body_ids``."""
    def record(msg_type: type, topic: str, key: str) -> None:
        probe.subscriptions[key] = probe.node.create_subscription(
            msg_type, topic, probe.messages[key].append, QoSProfile(depth=1000))
    record(String, f'{BODIES}/tracked', 'tracked')
    for body_id in body_ids:
        for kind, (_, _, msg_type) in RESULTS.items():
            record(msg_type, f'{BODIES}/{body_id}/{OUTPUT_NAMES[kind]}', f'{kind}/{body_id}')


def tracked(probe: Probe) -> list[list[str]]:
    return [body_ids_from_message(msg) for msg in probe.messages['tracked']]


def test_each_body_in_its_namespace_while_tracked(ros_context, tmp_path):
    checkpoint = make_checkpoint(tmp_path / 'k4abt.pt', 'k4abt-32')
    probe = Probe(ros_context, MarkerArray, input_reliable=False, prefix='/rep155_test')
    subscribe_rep155(probe, ('b0', 'b3'))
    node = NodeProcess(tmp_path, {
        'model_path': str(checkpoint), 'input_type': 'body_markers', 'tick_mode': 'timer',
        'tick_rate_hz': 50.0, 'diagnostics_rate_hz': DIAGNOSTICS_RATE_HZ,
        'topic_preset': 'rep155', 'input_topic': probe.topic_parameters['input_topic'],
        'diagnostics_topic': probe.topic_parameters['diagnostics_topic']})
    body_publishers = [s for key, s in probe.subscriptions.items() if '/' in key]
    try:
        probe.connect(node, ('tracked', 'diagnostics'), STARTUP_TIMEOUT_S)
        probe.spin_until(lambda: probe.messages['tracked'], 'a tracked list')
        # Ticking, discovered, and no body seen yet: no body's namespace exists.
        assert tracked(probe)[-1] == []
        assert not any(s.get_publisher_count() for s in body_publishers)
        # Nor do the default topics.
        assert all(probe.node.count_publishers(topic) == 0 for _, topic, _ in RESULTS.values())
        stamp = 1_000 * NS_PER_S

        def frame(bodies: tuple[int, ...]) -> MarkerArray:
            return body_marker_array({body: skeleton(32, stamp, body) for body in bodies},
                                     stamp, SENSOR_FRAME)

        deadline = time.monotonic() + 20.0
        while not all(probe.messages[f'{kind}/{body}'] for kind in RESULTS
                      for body in ('b0', 'b3')):
            assert time.monotonic() < deadline, f'no outputs of both bodies:\n{node.log()}'
            stamp += PERIOD_NS
            probe.publish(frame((0, 3)))
            probe.spin_for(0.02)
        probe.spin_until(lambda: ['b0', 'b3'] in tracked(probe), 'b0 and b3 tracked')
        for body, index in (('b0', 0), ('b3', 3)):
            motion = motion_from_trajectory(probe.messages[f'motion/{body}'][-1])
            assert motion.frame_id == SENSOR_FRAME and motion.future.shape == (HORIZON, 32, 3)
            assert abs(motion.future[..., 0].mean() - index) < 1.5  # each near its own body
            assert probe.messages[f'action/{body}'][-1].data in CLASS_NAMES
            assert all(f'body_{index}' in m.ns
                       for m in probe.messages[f'markers/{body}'][-1].markers)

        # Body 0 alone from now on: once the core forgets body 3 (10 s of stamps) its
        # namespace goes and the tracked list drops it; body 0's stays.
        b3_publishers = [s for key, s in probe.subscriptions.items() if key.endswith('/b3')]
        deadline = time.monotonic() + 20.0
        while any(s.get_publisher_count() for s in b3_publishers):
            assert time.monotonic() < deadline, f'the b3 publishers never went:\n{node.log()}'
            stamp += 10 * PERIOD_NS
            probe.publish(frame((0,)))
            probe.spin_for(0.02)
        seen = len(probe.messages['tracked'])
        probe.spin_until(lambda: len(probe.messages['tracked']) > seen, 'a later tracked list')
        assert tracked(probe)[-1] == ['b0']
        assert all(s.get_publisher_count() == 1 for key, s in probe.subscriptions.items()
                   if key.endswith('/b0'))
    finally:
        probe.close()
        assert node.stop() == 0, node.log()
