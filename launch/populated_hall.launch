<!-- The populated_hall experiment in simulation (config/scenarios/populated_hall.yaml: map populated_hall, 8 trolleys).
     roslaunch launch/populated_hall.launch [rviz:=true] [metrics:=true output_dir:=results/populated_hall] -->
<launch>
  <arg name="rviz" default="false"/>
  <arg name="metrics" default="true"/>
  <arg name="metrics_required" default="true"/>
  <arg name="record" default="false"/>
  <arg name="output_dir" default="$(dirname)/../results/populated_hall"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="lockstep" default="true"/>
  <arg name="actuation" default="driver"/>
  <arg name="lidar_rings" default="16"/>
  <arg name="map_file" default="$(dirname)/../maps/populated_hall.yaml" doc="the map the stack runs on (maps/built/populated_hall_built.yaml with built_map:=true: a map built by trolley_mapping)"/>
  <arg name="built_map" default="false" doc="true: map_file is a built map of this hall (launch/sim.launch)"/>
  <arg name="joint_states" default="true" doc="false: headless, no wheel/gripper joint states for rviz (launch/sim.launch)"/>
  <include file="$(dirname)/sim.launch">
    <arg name="scenario" value="populated_hall"/>
    <arg name="map" value="populated_hall"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="built_map" value="$(arg built_map)"/>
    <arg name="trolleys" value="8"/>
    <arg name="planner" value="true"/>
    <arg name="tracking_path" value="false"/>
    <arg name="leader_v_max" value="0.5"/>
    <arg name="follower_v_max" value="0.58"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="metrics" value="$(arg metrics)"/>
    <arg name="metrics_required" value="$(arg metrics_required)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="actuation" value="$(arg actuation)"/>
    <arg name="lidar_rings" value="$(arg lidar_rings)"/>
    <arg name="joint_states" value="$(arg joint_states)"/>
  </include>
</launch>
