<!-- Online mapping while a person drives the robot (rviz shows /map growing):
     roslaunch trolley_mapping mapping.launch robot:=leader save_path:=$HOME/maps/terminal
     rosservice call /mapping/save_map   (writes save_path.yaml + .pgm) -->
<launch>
  <arg name="robot" default="leader"/>
  <arg name="save_path" default="/tmp/trolley_map"/>
  <arg name="config" default="$(find trolley_mapping)/../../config/mapping.yaml"/>
  <node pkg="nodelet" type="nodelet" name="mapping" args="standalone trolley_mapping/MappingNodelet" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="save_path" value="$(arg save_path)"/>
  </node>
</launch>
