<?xml version="1.0"?>
<package format="2">
  <name>trolley_common</name>
  <version>0.1.0</version>
  <description>Shared assembly geometry (config/assembly.yaml), occupancy grid type and their ROS conversions.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nodelet</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_geometry_msgs</depend>
  <test_depend>gtest</test_depend>
  <test_depend>yaml-cpp</test_depend>
</package>
