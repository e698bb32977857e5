<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_bringup</name>
  <version>0.1.0</version>
  <description>No-ROS closed loop, graph launcher, rosbag recorder, offline analysis, benchmark and sweeps of the quadrotor ESO-MPC stack.</description>
  <maintainer email="maintainers@quad-eso-mpc.invalid">quad-eso-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>quad_common</exec_depend>
  <exec_depend>quad_sim</exec_depend>
  <exec_depend>quad_wind</exec_depend>
  <exec_depend>quad_control</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
