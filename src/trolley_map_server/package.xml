<?xml version="1.0"?>
<package format="2">
  <name>trolley_map_server</name>
  <version>0.1.0</version>
  <description>Map loader with map_server semantics (core library trolley_map_server_core, no ROS) and a nodelet publishing latched /map and /map_metadata.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>trolley_common</depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>nav_msgs</depend>
  <depend>yaml-cpp</depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>tf2</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
