<?xml version="1.0"?>
<package format="2">
  <name>trolley_bringup</name>
  <version>0.1.0</version>
  <description>Workspace-level pieces of the trolley transport stack: the launch files, configuration,
    maps and robot descriptions of the workspace root (launch/, config/, maps/, urdf/, installed into
    this package's share folder), metrics recorder, report generator, rviz configuration, end-to-end
    rostest suites and the dependency check.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>trolley_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <!-- the packages whose nodes and nodelets launch/ starts -->
  <exec_depend>trolley_common</exec_depend>
  <exec_depend>trolley_base_driver</exec_depend>
  <exec_depend>trolley_description</exec_depend>
  <exec_depend>trolley_ekf</exec_depend>
  <exec_depend>trolley_fsa</exec_depend>
  <exec_depend>trolley_hybrid_astar</exec_depend>
  <exec_depend>trolley_map_server</exec_depend>
  <exec_depend>trolley_marker_detect</exec_depend>
  <exec_depend>trolley_nmpc</exec_depend>
  <exec_depend>trolley_obstacle_detect</exec_depend>
  <exec_depend>trolley_sim</exec_depend>
  <exec_depend>trolley_localization</exec_depend>
  <exec_depend>trolley_mapping</exec_depend>
  <exec_depend>nodelet</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
