<launch>
  <!-- Map server (trolley_map_server/MapServerNodelet): publishes maps/<map>.yaml latched on
       /map and /map_metadata and serves /static_map.
       Load into an existing nodelet manager (arg manager) or, with standalone:=true, into its own. -->
  <arg name="manager" default="trolley_manager"/>
  <arg name="standalone" default="false"/>
  <arg name="map" default="narrow_space"/>
  <arg name="map_file" default="$(dirname)/../../maps/$(arg map).yaml"/>
  <arg name="frame_id" default="map"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="trolley_common" type="spawn_nodelet" name="map_server" args="trolley_map_server/MapServerNodelet $(arg manager)"
        output="screen">
    <param name="map_file" value="$(arg map_file)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
  </node>
</launch>
