<library path="lib/libtrolley_obstacle_detect_nodelet">
  <class name="trolley_obstacle_detect/ObstacleDetectNodelet" type="trolley_obstacle_detect::ObstacleDetectNodelet"
         base_class_type="nodelet::Nodelet">
    <description>LiDAR pedestrian detector: /leader/lidar/points, /follower/lidar/points, /map, /trolley/state -> /trolley/obstacles.</description>
  </class>
</library>
