<!-- The tracking experiment in simulation (config/scenarios/tracking.yaml: map tracking_area, 3 trolleys).
     roslaunch launch/tracking.launch [rviz:=true] [metrics:=true output_dir:=results/tracking] -->
<launch>
  <arg name="rviz" default="false"/>
  <arg name="metrics" default="true"/>
  <arg name="metrics_required" default="true"/>
  <arg name="record" default="false"/>
  <arg name="output_dir" default="$(dirname)/../results/tracking"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="lockstep" default="true"/>
  <arg name="actuation" default="driver"/>
  <arg name="lidar_rings" default="16"/>
  <arg name="joint_states" default="true" doc="false: headless, no wheel/gripper joint states for rviz (launch/sim.launch)"/>
  <include file="$(dirname)/sim.launch">
    <arg name="scenario" value="tracking"/>
    <arg name="map" value="tracking_area"/>
    <arg name="trolleys" value="3"/>
    <arg name="planner" value="false"/>
    <arg name="tracking_path" value="true"/>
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
