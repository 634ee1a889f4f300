<?xml version="1.0"?>
<package format="2">
  <name>trolley_mapping</name>
  <version>0.1.0</version>
  <description>2D LiDAR SLAM (the paper's GMapping step): key scans, scan-to-submap matching, a Ceres pose graph with branch-and-bound loop closures and log-odds occupancy rendering (core library trolley_mapping_core, no ROS); build_map (offline, from a rosbag), an online mapping nodelet, and a simulated mapping drive (sim_mapping_drive).</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>trolley_common</depend>
  <depend>trolley_map_server</depend>
  <depend>trolley_sim</depend>
  <depend>trolley_localization</depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>std_srvs</depend>
  <depend>rosbag</depend>
  <depend>librosbag-dev</depend>
  <depend>eigen</depend>
  <depend>ceres</depend>
  <depend>yaml-cpp</depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
