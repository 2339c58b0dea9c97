"""``topic_preset``: the default topic rule and REP-155's, the tracked-ids message, and the
parameter's validation (no ROS graph: the node's use of them is in
test/integration/node/test_rep155_topics.py)."""

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float32MultiArray, String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from msg_adapters.body_ids import body_ids_cdr, body_ids_from_message, body_ids_message
from msg_adapters.markers import SkeletonMarkerStyle
from msg_adapters.topics import is_topic_name
from ngc_ros.pipeline.outputs import OutputTopics, PredictionOutputs
from ngc_ros.pipeline.parameters import PredictorParameters, StartupError, parameters_from_values


def topics_of(**params: object) -> OutputTopics:
    return OutputTopics.from_parameters(PredictorParameters(**params))


def test_rep155_puts_every_body_in_its_namespace():
    topics = topics_of(topic_preset='rep155')
    assert topics.of_body(3) == [
        ('/humans/bodies/b3/predicted_motion', MultiDOFJointTrajectory),
        ('/humans/bodies/b3/predicted_motion/bounds', Float32MultiArray),
        ('/humans/bodies/b3/action', String),
        ('/humans/bodies/b3/action/scores', Float32MultiArray),
        ('/humans/bodies/b3/predicted_motion/markers', MarkerArray)]
    assert [topic for topic, _ in topics.of_body(0)][0] == '/humans/bodies/b0/predicted_motion'
    assert all(is_topic_name(topic) for body in (0, 3, 250) for topic, _ in topics.of_body(body))
    assert topics.permanent_bodies == ()            # body 0's topics come and go too
    assert topics.tracked == '/humans/bodies/tracked'
    assert len(topics_of(topic_preset='rep155', publish_markers=False).of_body(3)) == 4


def test_the_default_preset_is_the_topic_contract():
    topics = topics_of()
    assert [topic for topic, _ in topics.of_body(0)] == [
        '/human/predicted_motion', '/human/predicted_motion/bounds', '/human/action',
        '/human/action/scores', '/human/predicted_motion/markers']
    assert topics.of_body(3)[2][0] == '/human/action/body_3'
    assert topics.permanent_bodies == (0,) and topics.tracked is None


def test_the_tracked_message_lists_the_ids_in_order_only_under_rep155():
    style = SkeletonMarkerStyle()
    rep155 = PredictionOutputs(topics_of(topic_preset='rep155'), [], style)
    topic, msg_type, payload = rep155.tracked_message({12, 0, 3})
    assert (topic, msg_type) == ('/humans/bodies/tracked', String)
    msg = deserialize_message(payload, String)
    assert msg.data == 'b0,b3,b12' and body_ids_from_message(msg) == ['b0', 'b3', 'b12']
    assert body_ids_from_message(deserialize_message(rep155.tracked_message([]).payload,
                                                     String)) == []
    assert PredictionOutputs(topics_of(), [], style).tracked_message([0]) is None


def test_body_ids_message_round_trip_and_bytes():
    ids = ['b0', 'body_7']
    msg = body_ids_message(ids)
    assert body_ids_cdr(ids) == serialize_message(msg)
    assert body_ids_from_message(deserialize_message(serialize_message(msg), String)) == ids
    for bad in (['a,b'], ['']):
        with pytest.raises(ValueError, match='non-empty'):
            body_ids_message(bad)


def test_the_preset_is_validated_and_names_its_conflicts():
    with pytest.raises(StartupError, match=r"topic_preset must be one of \('default', "
                                           r"'rep155'\) \(got 'ros4hri'\)"):
        parameters_from_values({'topic_preset': 'ros4hri'}, pytest.fail)
    with pytest.raises(StartupError) as error:
        parameters_from_values({'topic_preset': 'rep155', 'action_topic': '/mine',
                                'markers_topic': '/m'}, pytest.fail)
    assert str(error.value).count('\n') == 0
    assert ('topic_preset rep155 names the outputs itself: leave action_topic, markers_topic '
            'at the default') in str(error.value)
    # The other topics are the node's own, not per body: they stay settable.
    assert parameters_from_values({'topic_preset': 'rep155', 'input_topic': '/in',
                                   'diagnostics_topic': '/d'}, pytest.fail).problems() == []
    assert parameters_from_values({'action_topic': '/mine'}, pytest.fail).problems() == []
