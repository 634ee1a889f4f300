<library path="lib/libtrolley_mapping_nodelet">
  <class name="trolley_mapping/MappingNodelet" type="trolley_mapping::MappingNodelet" base_class_type="nodelet::Nodelet">
    <description>Online 2D SLAM while a person drives the robot: /map (latched, every publish_period), tf map -> robot/odom, service ~save_map (std_srvs/Trigger) writing ~save_path.yaml/.pgm.</description>
  </class>
</library>
