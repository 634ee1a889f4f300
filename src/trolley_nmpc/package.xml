<?xml version="1.0"?>
<package format="2">
  <name>trolley_nmpc</name>
  <version>0.1.0</version>
  <description>Collaborative NMPC of the two-robot trolley assembly: an Ipopt TNLP with hand-derived
    derivatives (core library, no ROS), its nodelet, the paper's tracking path publisher and a benchmark.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>diagnostic_updater</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>boost</depend>
  <depend>trolley_msgs</depend>
  <depend>trolley_common</depend>
  <depend>ipopt</depend>
  <depend>eigen</depend>
  <test_depend>gtest</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>trolley_map_server</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
