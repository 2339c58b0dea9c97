"""Joint names of the Azure Kinect Body Tracking SDK (K4ABT) skeleton.

Pure data in the data layer: the layout registry builds 'k4abt-32' from it. The
order is the SDK's ``k4abt_joint_id_t`` order, which the Azure Kinect ROS driver
uses as the joint index in marker ids (``body_id * 100 + joint index``). The
joint count is these names' length, the one place it is stated: callers of
``msg_adapters.body_tracking.bodies_from_marker_array`` (which imports nothing of
ngc_ros) pass it.
"""

K4ABT_JOINT_NAMES: tuple[str, ...] = (
    'PELVIS', 'SPINE_NAVEL', 'SPINE_CHEST', 'NECK',
    'CLAVICLE_LEFT', 'SHOULDER_LEFT', 'ELBOW_LEFT', 'WRIST_LEFT',
    'HAND_LEFT', 'HANDTIP_LEFT', 'THUMB_LEFT',
    'CLAVICLE_RIGHT', 'SHOULDER_RIGHT', 'ELBOW_RIGHT', 'WRIST_RIGHT',
    'HAND_RIGHT', 'HANDTIP_RIGHT', 'THUMB_RIGHT',
    'HIP_LEFT', 'KNEE_LEFT', 'ANKLE_LEFT', 'FOOT_LEFT',
    'HIP_RIGHT', 'KNEE_RIGHT', 'ANKLE_RIGHT', 'FOOT_RIGHT',
    'HEAD', 'NOSE', 'EYE_LEFT', 'EAR_LEFT', 'EYE_RIGHT', 'EAR_RIGHT',
)
