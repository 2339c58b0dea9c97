<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ngc_ros</name>
  <version>0.1.0</version>
  <description>Non-local Graph Convolutional (NGC) network for joint human motion prediction and action recognition, as a ROS 2 perception node with offline MCAP replay.</description>
  <maintainer email="ngc-ros@example.org">ngc_ros developers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-threadpoolctl</exec_depend>
  <!-- Not in rosdep's Debian keys on every distro: install with pip (requirements.txt). -->
  <exec_depend>python3-pytorch-pip</exec_depend>
  <!-- ONNX Runtime (CPU build; python3-onnxruntime-gpu-pip for CUDA) runs the network,
       onnx is what torch's exporter writes the graph with. -->
  <exec_depend>python3-onnxruntime-pip</exec_depend>
  <exec_depend>python3-onnx-pip</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-mcap-ros2-support-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>ament_flake8</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
