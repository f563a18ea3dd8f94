<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mka_bringup</name>
  <version>0.1.0</version>
  <description>Bringup of the MKA cell: the composed runner (cell), its monitor and report, launch files, RViz config and the cell's parameter files.</description>
  <maintainer email="maintainers@mka-cell.invalid">MKA cell maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>mka_msgs_py</exec_depend>
  <exec_depend>mka_perception</exec_depend>
  <exec_depend>mka_grasp</exec_depend>
  <exec_depend>mka_ur5_inspire</exec_depend>
  <exec_depend>mka_sim</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>realsense2_camera</exec_depend>
  <exec_depend>ur_robot_driver</exec_depend>
  <exec_depend>rviz2</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
