<!-- The narrow_space experiment in simulation (config/scenarios/narrow_space.yaml: map narrow_space, 5 trolleys).
     roslaunch launch/narrow_space.launch [rviz:=true] [metrics:=true output_dir:=results/narrow_space] -->
<launch>
  <arg name="rviz" default="false"/>
  <arg name="metrics" default="true"/>
  <arg name="metrics_required" default="true"/>
  <arg name="record" default="false"/>
  <arg name="output_dir" default="$(dirname)/../results/narrow_space"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="lockstep" default="true"/>
  <arg name="actuation" default="driver"/>
  <arg name="lidar_rings" default="16"/>
  <arg name="joint_states" default="true" doc="false: headless, no wheel/gripper joint states for rviz (launch/sim.launch)"/>
  <include file="$(dirname)/sim.launch">
    <arg name="scenario" value="narrow_space"/>
    <arg name="map" value="narrow_space"/>
    <arg name="trolleys" value="5"/>
    <arg name="planner" value="true"/>
    <arg name="tracking_path" value="false"/>
    <arg name="leader_v_max" value="0.6"/>
    <arg name="follower_v_max" value="0.7"/>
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
