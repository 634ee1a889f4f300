<!-- trolley_ekf/EkfNodelet: asynchronous EKF of the assembly -> /trolley/state, tf map->assembly.
     Needs /trolley/assembly (config/assembly.yaml) on the parameter server. -->
<launch>
  <!-- nodelet manager to load into -->
  <arg name="manager" default="trolley_manager"/>
  <!-- true: start an own manager named $(arg manager) -->
  <arg name="standalone" default="false"/>
  <!-- parameter file (documented template) -->
  <arg name="config" default="$(dirname)/../../config/ekf.yaml"/>
  <!-- output rate [Hz] -->
  <arg name="rate" default="50.0"/>
  <arg name="publish_tf" default="true"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="trolley_common" type="spawn_nodelet" name="trolley_ekf" args="trolley_ekf/EkfNodelet $(arg manager)"
        output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="publish_tf" value="$(arg publish_tf)"/>
  </node>
</launch>
