<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_kernels</name>
  <version>0.2.0</version>
  <description>Compiled (numba) loops over the cases of quad_batch's parts: the plant step, its check, the lead outputs, the Dryden step, the observers and laws, the metric series. Each restates its numpy twin's operations in order, so the floats are the same bit for bit.</description>
  <maintainer email="maintainers@quad-eso-mpc.invalid">quad-eso-mpc maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>quad_common</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- pip only (no rosdep key): numba; see setup.py -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
