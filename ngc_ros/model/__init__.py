"""The NGC network (paper sections III-IV): pure torch, no ROS imports."""
