"""ROS 2 message <-> numpy adapters for ngc_ros.

Each submodule converts one family of messages and nothing else: no torch, no
model, no node state. The package ``__init__`` deliberately imports nothing.

Submodules:
    stamps         builtin_interfaces Time/Duration and rosgraph_msgs Clock
    skeleton       geometry_msgs/PoseArray  <-> one (N, 3) skeleton frame
    trajectory     trajectory_msgs/MultiDOFJointTrajectory <-> predicted motion
    action         std_msgs String label and Float32MultiArray class scores
    markers        visualization_msgs/MarkerArray of a predicted skeleton (RViz)
    body_tracking  Azure Kinect body-tracking MarkerArray <-> frames per body
    diagnostics    diagnostic_msgs DiagnosticArray / DiagnosticStatus
    xyz            shared shape checks and Point <-> array conversion
    cdr            CDR writer (zero-padded), templates (CdrTemplate: one serialised
                   message, stamps and float64 slots filled per message) and reader
                   (input PoseArrays, node and replay, and trajectories from their bytes)
    topics         message class of each contract topic, topic-name check, QoS profiles
"""
