<?xml version="1.0"?>
<package format="2">
  <name>trolley_description</name>
  <version>0.1.0</version>
  <description>Robot descriptions of the trolley assembly (urdf/ at the workspace root): the URDF test against config/assembly.yaml and the joint-state bridge that feeds robot_state_publisher.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>trolley_msgs</depend>
  <depend>trolley_common</depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>urdfdom</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <test_depend>tf2_ros</test_depend>
  <test_depend>tf2</test_depend>
  <test_depend>geometry_msgs</test_depend>
</package>
