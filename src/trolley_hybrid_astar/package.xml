<?xml version="1.0"?>
<package format="2">
  <name>trolley_hybrid_astar</name>
  <version>0.1.0</version>
  <description>Global path planner: Hybrid A* for the two-robot trolley assembly as one car-like
    virtual vehicle with front and rear steer, hosted in OMPL (core library without ROS), with a
    nodelet serving the /trolley/transport action and publishing /trolley/global_path.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>tf2</depend>
  <depend>trolley_msgs</depend>
  <depend>trolley_common</depend>
  <depend>trolley_map_server</depend>
  <depend>ompl</depend>
  <depend>yaml-cpp</depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
