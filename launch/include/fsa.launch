<launch>
  <!-- Behavior selector (trolley_fsa/FsaNodelet):
       /trolley/obstacles, /trolley/state, /trolley/nmpc/{leader,follower}_plan, /trolley/transport/status
       -> /trolley/behavior (10 Hz), /trolley/fsa/roi_markers. Parameters: config/fsa.yaml (also
       dynamic_reconfigure); the bodies of its protective fields from /trolley/assembly (load it first).
       A bad parameter is a FATAL naming the key and the spawner exits non-zero. -->
  <arg name="manager" default="trolley_manager"/>
  <arg name="standalone" default="false"/>
  <arg name="config" default="$(dirname)/../../config/fsa.yaml"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="trolley_common" type="spawn_nodelet" name="fsa" args="trolley_fsa/FsaNodelet $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>
