<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_batch</name>
  <version>0.2.0</version>
  <description>Batched closed loop: B cases at once as numpy arrays (plant, wind, sensors, references, observers, laws, metrics), step for step the scalar loop's.</description>
  <maintainer email="maintainers@quad-eso-mpc.invalid">quad-eso-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>quad_common</exec_depend>
  <exec_depend>quad_sim</exec_depend>
  <exec_depend>quad_wind</exec_depend>
  <exec_depend>quad_control</exec_depend>
  <exec_depend>quad_kernels</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
