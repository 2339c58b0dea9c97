"""The ROS-free inference core shared by the live node and offline replay."""
