<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_bringup</name>
  <version>0.2.0</version>
  <description>Launcher (processes, one process, no ROS), scenarios, the no-ROS loop, the in-process graph and sweeps of the quadrotor ESO-MPC stack.</description>
  <maintainer email="maintainers@quad-eso-mpc.invalid">quad-eso-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>quad_common</exec_depend>
  <exec_depend>quad_ros</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>quad_sim</exec_depend>
  <exec_depend>quad_wind</exec_depend>
  <exec_depend>quad_control</exec_depend>
  <exec_depend>quad_recording</exec_depend>
  <exec_depend>quad_batch</exec_depend>
  <exec_depend>quad_analysis</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- pip only (no rosdep key): dask[distributed] for quad-sweep; see setup.py -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
