<?xml version="1.0"?>
<package format="2">
  <name>trolley_sim</name>
  <version>0.1.0</version>
  <description>Headless simulator of the two-robot trolley transport: unicycles with lag, slip and the
    compliant trolley stack, social-force people, AMCL-like localization and Ouster OS1-like LiDARs
    ray-cast in 3D, publishing /clock at a configurable real-time factor.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>rosgraph_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>trolley_map_server</depend>
  <depend>trolley_msgs</depend>
  <depend>trolley_common</depend>
  <depend>yaml-cpp</depend>
  <depend>boost</depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
