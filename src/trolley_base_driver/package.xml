<?xml version="1.0"?>
<package format="2">
  <name>trolley_base_driver</name>
  <version>0.1.0</version>
  <description>
    Chassis driver for the differential-drive robots: CANopen (CiA 301) with CiA 402 wheel drives in
    profile velocity mode over SocketCAN or a UDP Ethernet-CAN gateway; odometry, cmd_vel watchdog,
    heartbeat/fault/bus-off recovery, e-stop. Includes a CiA 402 drive emulator nodelet that the
    simulator drives its wheels through.
  </description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>tf2_ros</depend>
  <depend>diagnostic_updater</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>trolley_common</depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
