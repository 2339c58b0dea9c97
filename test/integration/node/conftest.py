"""The DDS context of the node tests: one per test module, on this run's own domain id."""
import pytest
import rclpy
from node_helpers import DOMAIN_ID
from rclpy.context import Context


@pytest.fixture(scope='module')
def ros_context():
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        patch.setenv('ROS_DOMAIN_ID', str(DOMAIN_ID))
        context = Context()
        rclpy.init(context=context, domain_id=DOMAIN_ID)
        yield context
        rclpy.shutdown(context=context)
