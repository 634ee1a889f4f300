<!-- The follower robot (real hardware): its chassis driver, its robot description and the
     reflective-marker extractor on its LiDAR (/follower/lidar/points -> /trolley/marker), in one
     nodelet manager. Set ROS_MASTER_URI to the leader's master first (see README).
     Example: roslaunch launch/follower.launch trolleys:=5 can_interface:=can0 -->
<launch>
  <arg name="trolleys" default="5" doc="number of nested trolleys N (same as the leader's)"/>
  <arg name="transport" default="socketcan" doc="socketcan | udp (Ethernet-CAN gateway)"/>
  <arg name="can_interface" default="can0"/>
  <arg name="gateway_host" default="192.168.1.11" doc="udp: the gateway's address"/>
  <arg name="gateway_port" default="20012" doc="udp: the gateway's UDP port"/>
  <arg name="driver_port" default="20011" doc="udp: the driver's own UDP port (where the gateway sends)"/>
  <arg name="use_sim_time" default="false" doc="true: run on /clock (the simulator: scripts/two-machine, launch/sim_world.launch)"/>
  <arg name="driver_config" default="$(dirname)/../config/base_driver.yaml" doc="node ids, counts, gear, polarity"/>
  <arg name="localization" default="lidar" doc="lidar: trolley_localization on the follower's OS1 (/follower/localization/pose, tf map->follower/odom; /map from the leader); none: bring your own localizer"/>
  <arg name="load_assembly" default="true" doc="load config/assembly.yaml here too (same file and trolleys as the leader), so the driver has the wheel geometry whichever robot starts first"/>

  <param if="$(arg use_sim_time)" name="/use_sim_time" value="true"/>
  <include if="$(arg load_assembly)" file="$(dirname)/include/assembly.launch">
    <arg name="trolleys" value="$(arg trolleys)"/>
  </include>
  <node pkg="nodelet" type="nodelet" name="follower_manager" args="manager" output="screen">
    <param name="num_worker_threads" value="4"/>
  </node>
  <include file="$(dirname)/include/base_driver.launch">
    <arg name="robot" value="follower"/>
    <arg name="manager" value="follower_manager"/>
    <arg name="transport" value="$(arg transport)"/>
    <arg name="can_interface" value="$(arg can_interface)"/>
    <arg name="gateway_host" value="$(arg gateway_host)"/>
    <arg name="emulator_port" value="$(arg gateway_port)"/>
    <arg name="driver_port" value="$(arg driver_port)"/>
    <arg name="config" value="$(arg driver_config)"/>
  </include>
  <include file="$(dirname)/include/description.launch">
    <arg name="leader" value="false"/>
  </include>
  <include file="$(dirname)/include/marker.launch">
    <arg name="manager" value="follower_manager"/>
  </include>
  <include if="$(eval localization == 'lidar')" file="$(dirname)/include/localization.launch">
    <arg name="robot" value="follower"/>
    <arg name="manager" value="follower_manager"/>
  </include>
</launch>
