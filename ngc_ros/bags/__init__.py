"""ROS 2 bags for ngc_ros: MCAP reading and writing, recording, playback, replay, datasets.

Reading and writing (no DDS):
    reader          rosbag2 directories (MCAP or SQLite) and bare .mcap files; damage-tolerant
    writer          deterministic rosbag2-compatible MCAP bags
    message_types   rclpy message classes, CDR and bag schemas by type name
    qos             offered QoS profiles as rosbag2 stores them (the node's named
                    profiles are msg_adapters.topics.qos_profile)
    errors          the BagError hierarchy and the CLI exit codes
On DDS:
    ros_session     one rclpy node spun in the caller's thread
    recorder        topics -> bag as messages arrive
    player          bag -> topics in real time, with /clock
    live_playback   play and record around a live node
    node_process    the predictor node as a separate process
Through the predictor's pipeline (ngc_ros.pipeline; no ngc_ros.node import):
    offline_replay  params file -> parameters; bag -> pipeline -> output bag, on bag time
    prediction_error, replay_summary, output_comparison, demo_figure
Datasets:
    dataset_motion, skeleton_bag, bundled (the bags in bags/)
"""
