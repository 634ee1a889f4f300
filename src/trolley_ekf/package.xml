<?xml version="1.0"?>
<package format="2">
  <name>trolley_ekf</name>
  <version>0.1.0</version>
  <description>Asynchronous EKF of the two-robot trolley assembly: both robots' localization, odometry
    and the follower's LiDAR marker measurement of the leader, with gating, history replay for late
    measurements, jump resets and per-sensor staleness. Core library (Eigen only) + nodelet.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>eigen</depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <depend>trolley_msgs</depend>
  <depend>trolley_common</depend>
  <test_depend>gtest</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
