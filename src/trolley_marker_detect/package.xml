<?xml version="1.0"?>
<package format="2">
  <name>trolley_marker_detect</name>
  <version>0.1.0</version>
  <description>
    Finds the leader's retroreflective marker cylinder in the follower's LiDAR frame (crop,
    intensity threshold, Euclidean clustering, fixed-radius circle fit) and publishes the leader's
    position in follower/base_link with its covariance for the EKF. Core library (PCL only), a
    nodelet, a synthetic Ouster OS1-128 frame generator, tests and a benchmark.
  </description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>trolley_msgs</depend>
  <depend>trolley_common</depend>
  <depend>eigen</depend>
  <depend>libpcl-all-dev</depend>

  <test_depend>gtest</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>diagnostic_msgs</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
