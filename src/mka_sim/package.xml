<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mka_sim</name>
  <version>0.1.0</version>
  <description>MuJoCo simulated cell: UR5 + Inspire-like hand + tools + RGB-D camera, the mujoco arm backend, recorder and closed-loop FGS/TPC evaluation.</description>
  <maintainer email="maintainers@mka-cell.invalid">MKA cell maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>mka_msgs_py</exec_depend>
  <exec_depend>mka_perception</exec_depend>
  <exec_depend>mka_grasp</exec_depend>
  <exec_depend>mka_ur5_inspire</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
