"""The rclpy predictor node: a thin shell that wires ROS topics to the inference core.

Message conversion lives in :mod:`msg_adapters`, all inference logic in
:mod:`ngc_ros.core`; this package only declares parameters, QoS, publishers,
subscriptions, threading and diagnostics.
"""
