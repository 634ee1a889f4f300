<?xml version="1.0"?>
<package format="2">
  <name>trolley_fsa</name>
  <version>0.1.0</version>
  <description>Behavior selector of the trolley transport stack: the paper's finite-state automaton
    (Navigation, Limited Navigation, Deceleration, Waiting) that yields to pedestrians in a polar
    region of interest about the leader. Plain C++ core plus a nodelet.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>diagnostic_updater</depend>
  <depend>actionlib_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>trolley_msgs</depend>
  <depend>trolley_common</depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
