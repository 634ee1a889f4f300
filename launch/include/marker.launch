<!-- The leader-marker extractor (trolley_marker_detect) on the follower's LiDAR.
     Needs /trolley/assembly loaded (launch/include/assembly.launch or config/assembly.yaml). -->
<launch>
  <arg name="manager" default="trolley_manager"/>
  <arg name="standalone" default="false"/>
  <arg name="points" default="/follower/lidar/points"/>
  <arg name="marker" default="/trolley/marker"/>
  <arg name="state" default="/trolley/state"/>
  <arg name="config" default="$(dirname)/../../config/marker.yaml"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <node pkg="trolley_common" type="spawn_nodelet" name="marker_detect"
        args="trolley_marker_detect/MarkerDetectNodelet $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <remap from="lidar_points" to="$(arg points)"/>
    <remap from="marker" to="$(arg marker)"/>
    <remap from="state" to="$(arg state)"/>
  </node>
</launch>
