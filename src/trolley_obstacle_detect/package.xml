<?xml version="1.0"?>
<package format="2">
  <name>trolley_obstacle_detect</name>
  <version>0.1.0</version>
  <description>LiDAR dynamic-obstacle (pedestrian) detector of the trolley transport stack: ground
    removal, map-based background subtraction, removal of the assembly, Euclidean clustering and
    constant-velocity Kalman tracking. PCL core plus a nodelet publishing /trolley/obstacles.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>pcl_conversions</depend>
  <depend>libpcl-all-dev</depend>
  <depend>eigen</depend>
  <depend>boost</depend>
  <depend>trolley_msgs</depend>
  <depend>trolley_common</depend>
  <test_depend>gtest</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
