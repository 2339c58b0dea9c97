"""Dataset readers, skeleton layouts, kinematics, windows and synthetic motion (numpy only).

Nothing in this package imports rclpy or ROS message packages, so training and
evaluation run without ROS.
"""
