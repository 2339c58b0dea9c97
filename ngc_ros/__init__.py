"""ngc_ros: NGC joint human motion prediction and action recognition for ROS 2."""
