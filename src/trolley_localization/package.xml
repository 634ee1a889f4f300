<?xml version="1.0"?>
<package format="2">
  <name>trolley_localization</name>
  <version>0.1.0</version>
  <description>LiDAR localization of each robot on the 2D map (the paper's AMCL): Monte Carlo
    localization with KLD-sampling, the likelihood-field model and augmented MCL, refined by a
    robust scan-to-map matcher on a signed distance field (shared with trolley_mapping).
    Core library (Eigen only) + nodelet + loc_bench.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>eigen</depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>message_filters</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_srvs</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <depend>trolley_common</depend>
  <build_depend>trolley_sim</build_depend>  <!-- loc_bench runs on the simulator's core -->
  <test_depend>gtest</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>trolley_map_server</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
