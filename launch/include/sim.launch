<launch>
  <!-- Headless simulator (trolley_sim/SimNodelet): publishes /clock, /sim/ground_truth,
       /sim/pedestrians, /sim/events, /sim/markers, /<robot>/localization/pose,
       /<robot>/lidar/points, tf map-><robot>/odom and, in direct mode, /<robot>/odom with tf
       odom->base_link from /<robot>/cmd_vel; in driver mode it moves the wheels by
       /<robot>/wheels/command (its drives quick-stop when those stop) and reads /<robot>/cmd_vel and
       /<robot>/odom only to detect a robot moving without a controller (SimEvent RUNAWAY);
       /<robot>/wheels/state in both modes. It compares /map with the scenario's map (ERROR if they
       differ). An invalid scenario, map or parameter fails the load: this spawner exits non-zero.
       Parameters: config/sim.yaml; the scenario from config/scenarios/<scenario>.yaml (its map
       from maps/). Set /use_sim_time true and load /trolley/assembly with the scenario's
       trolley_count (assembly.launch trolleys:=...). With publish_goal:=true the scenario's goal
       is published (latched) on /trolley/goal goal_delay sim seconds after the start. -->
  <arg name="manager" default="trolley_manager"/>
  <arg name="standalone" default="false"/>
  <arg name="config" default="$(dirname)/../../config/sim.yaml"/>
  <arg name="scenario" default="tracking" doc="tracking | narrow_space | populated_hall | airport"/>
  <arg name="scenario_file" default="$(dirname)/../../config/scenarios/$(arg scenario).yaml"/>
  <arg name="maps_dir" default="$(dirname)/../../maps"/>
  <arg name="mode" default="direct" doc="direct (cmd_vel) or driver (wheels/command from the drive emulator)"/>
  <arg name="real_time_factor" default="1.0" doc="0 = as fast as possible"/>
  <arg name="lockstep" default="false" doc="wait for each NMPC cycle (/trolley/nmpc/status) before sim time passes it"/>
  <arg name="lidar_rings" default="16"/>
  <arg name="publish_goal" default="false" doc="publish the scenario goal on /trolley/goal"/>
  <arg name="built_map" default="false" doc="true: /map was built from a drive (trolley_mapping build_map), so it differs from the scenario's map by design"/>
  <arg name="goal_delay" default="2.0" doc="[s] sim time before the goal is published"/>
  <arg name="follower_points_topic" default="/follower/lidar/points" doc="where the follower's simulated cloud is published (launch/sim_world.launch: relayed by the follower's computer)"/>
  <arg name="follower_pose_topic" default="/follower/localization/pose" doc="where the follower's simulated localization is published (localization:=truth)"/>
  <arg name="localization" default="truth" doc="truth: the simulator publishes /ROBOT/localization/pose (truth + noise) and tf map-&gt;ROBOT/odom; lidar: our localizer does, the simulator pose goes to /ROBOT/localization/sim_pose"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="trolley_common" type="spawn_nodelet" name="sim" args="trolley_sim/SimNodelet $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="maps_dir" value="$(arg maps_dir)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="lidar/rings" value="$(arg lidar_rings)"/>
    <param name="publish_goal" value="$(arg publish_goal)"/>
    <param name="built_map" value="$(arg built_map)"/>
    <param name="goal_delay" value="$(arg goal_delay)"/>
    <remap from="/follower/lidar/points" to="$(arg follower_points_topic)"/>
    <param if="$(eval localization == 'lidar')" name="publish_map_odom_tf" value="false"/>
    <remap if="$(eval localization == 'lidar')" from="/leader/localization/pose" to="/leader/localization/sim_pose"/>
    <remap if="$(eval localization == 'lidar')" from="/follower/localization/pose" to="/follower/localization/sim_pose"/>
    <remap unless="$(eval localization == 'lidar')" from="/follower/localization/pose" to="$(arg follower_pose_topic)"/>
  </node>
</launch>
