<!-- trolley_localization/LocalizationNodelet for one robot (the paper's AMCL): /<robot>/lidar/points
     (or a LaserScan), tf <robot>/odom -> <robot>/base_link and /map in; /<robot>/localization/pose,
     tf map -> <robot>/odom, /<robot>/localization/particles, /diagnostics out; /<robot>/initialpose
     (rviz "2D Pose Estimate") and the service /<robot>/global_localization.
     Example: roslaunch launch/include/localization.launch robot:=leader standalone:=true -->
<launch>
  <arg name="robot" default="leader"/>
  <arg name="manager" default="$(arg robot)_manager"/>
  <arg name="standalone" default="false" doc="true: start an own manager named $(arg manager)"/>
  <arg name="config" default="$(dirname)/../../config/localization.yaml"/>
  <arg name="initial_pose_topic" default="" doc="one-shot initial pose source (simulation: the simulator's truth + noise)"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="trolley_common" type="spawn_nodelet" name="$(arg robot)_localization"
        args="trolley_localization/LocalizationNodelet $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="initial_pose_topic" value="$(arg initial_pose_topic)"/>
  </node>
</launch>
