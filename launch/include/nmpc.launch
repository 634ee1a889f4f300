<!-- Collaborative NMPC (trolley_nmpc/NmpcNodelet) and, optionally, the paper's tracking path
     publisher (trolley_nmpc/TrackingPathPublisherNodelet) instead of the global planner.
     Needs /trolley/assembly (launch/include/assembly.launch or config/assembly.yaml). -->
<launch>
  <arg name="manager" default="trolley_manager"/>
  <arg name="standalone" default="false"/>
  <arg name="config" default="$(dirname)/../../config/nmpc.yaml"/>
  <arg name="tracking_path" default="false"/>
  <arg name="state_topic" default="/trolley/state"/>
  <arg name="path_topic" default="/trolley/global_path"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <node pkg="trolley_common" type="spawn_nodelet" name="nmpc" args="trolley_nmpc/NmpcNodelet $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <remap from="trolley/state" to="$(arg state_topic)"/>
    <remap from="trolley/global_path" to="$(arg path_topic)"/>
  </node>

  <node if="$(arg tracking_path)" pkg="trolley_common" type="spawn_nodelet" name="tracking_path_publisher"
        args="trolley_nmpc/TrackingPathPublisherNodelet $(arg manager)" output="screen">
    <remap from="trolley/global_path" to="$(arg path_topic)"/>
  </node>
</launch>
