<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.0</version>
  <description>
    The tf2_msgs/msg/TFMessage interface only (the message /tf carries), built from source for
    the pip-installed Jazzy environment, where no tf2_msgs wheel exists.  Same name, fields and
    so the same type hash as tf2_msgs of ROS 2 Jazzy; its services, actions and TF2Error are
    left out.  Built by scripts/build_tf2_msgs.sh.
  </description>
  <maintainer email="quad-eso-mpc@example.invalid">quad-eso-mpc</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>geometry_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
