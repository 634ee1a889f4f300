<launch>
  <!-- LiDAR dynamic-obstacle detector (trolley_obstacle_detect/ObstacleDetectNodelet):
       /leader/lidar/points, /follower/lidar/points, /map, /trolley/state, tf map-><robot>/lidar
       -> /trolley/obstacles (map frame, at the leader LiDAR's rate). Parameters: config/obstacles.yaml;
       the assembly from /trolley/assembly. -->
  <arg name="manager" default="trolley_manager"/>
  <arg name="standalone" default="false"/>
  <arg name="config" default="$(dirname)/../../config/obstacles.yaml"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="trolley_common" type="spawn_nodelet" name="obstacle_detect"
        args="trolley_obstacle_detect/ObstacleDetectNodelet $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>
