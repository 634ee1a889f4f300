<launch>
  <!-- Behavior selector (trolley_fsa/FsaNodelet):
       /trolley/obstacles, /trolley/state, /trolley/transport/status -> /trolley/behavior (10 Hz),
       /trolley/fsa/roi_markers. Parameters: config/fsa.yaml (also dynamic_reconfigure). -->
  <arg name="manager" default="trolley_manager"/>
  <arg name="standalone" default="false"/>
  <arg name="config" default="$(dirname)/../../config/fsa.yaml"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="trolley_common" type="spawn_nodelet" name="fsa" args="trolley_fsa/FsaNodelet $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>
