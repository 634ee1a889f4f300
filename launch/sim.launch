<!-- Everything on one machine with the simulator, on /use_sim_time:
     simulator (+ drive emulators), both base drivers over CAN-over-UDP on loopback, map server,
     robot descriptions, EKF, marker extractor, obstacle detector, behavior selector, planner, NMPC.
     The per-experiment launch files (tracking, narrow_space, populated_hall, airport) set the
     scenario's arguments; with this file alone keep map and trolleys consistent with the scenario.
     Example: roslaunch launch/sim.launch scenario:=narrow_space map:=narrow_space trolleys:=5 rviz:=true
     A generated scenario: roslaunch launch/sim.launch scenario:=NAME scenario_file:=/tmp/x.yaml map:=MAP trolleys:=N
       metrics:=true output_dir:=DIR
     Start-up errors end the launch: a nodelet that cannot start (onInit throws) makes its spawner
     (trolley_common/spawn_nodelet) print "<name> (<type>) failed to start: <reason>" and SIGINT
     roslaunch; the recorder writes metrics.json with outcome "aborted" and the reason. The recorder
     also aborts on its wall-clock limit and when /clock stops (src/trolley_bringup/README.md). -->
<launch>
  <arg name="scenario" default="narrow_space" doc="config/scenarios/SCENARIO.yaml (and the run's name)"/>
  <arg name="scenario_file" default="$(dirname)/../config/scenarios/$(arg scenario).yaml" doc="any scenario YAML (e.g. a generated one); its map: must be the map below"/>
  <arg name="map" default="narrow_space" doc="maps/MAP.yaml (the scenario's map)"/>
  <arg name="map_file" default="$(dirname)/../maps/$(arg map).yaml" doc="any map_server YAML served on /map (the recorder aborts the run when it is not the scenario's map, unless built_map)"/>
  <arg name="built_map" default="false" doc="true: map_file is a map built from a drive (scripts/map-from-sim, trolley_mapping build_map) of the scenario's world; the simulator keeps the true walls, the stack runs on the built map"/>
  <arg name="trolleys" default="5" doc="number of trolleys N (the scenario's trolley_count)"/>
  <arg name="assembly_file" default="$(dirname)/../config/assembly.yaml" doc="the assembly's dimensions (loaded under /trolley/assembly)"/>
  <arg name="real_time_factor" default="1.0" doc="simulated seconds per wall second (0 = as fast as possible)"/>
  <arg name="lockstep" default="true" doc="sim time waits for each NMPC cycle, so the solver's wall-clock time is not sim time (true: factors above 2x hold)"/>
  <arg name="actuation" default="driver" doc="driver: cmd_vel -> base driver -> CAN/UDP -> drive emulator -> wheels; direct: cmd_vel -> wheels"/>
  <arg name="lidar_rings" default="16" doc="rings of the simulated OS1 LiDARs (128 works, slower)"/>
  <arg name="joint_states" default="true" doc="false: no wheel and gripper joint states (rviz draws the wheels without transforms); headless benchmarks"/>
  <arg name="planner" default="true" doc="false: no Hybrid A* (the tracking experiment publishes a fixed path)"/>
  <arg name="tracking_path" default="false" doc="true: publish the paper's tracking reference path"/>
  <arg name="leader_v_max" default="0.6" doc="leader speed limit [m/s]"/>
  <arg name="follower_v_max" default="0.7" doc="follower speed limit [m/s]"/>
  <arg name="nmpc_state_topic" default="/trolley/state" doc="/sim/ground_truth: control from the true state (debugging the estimator)"/>
  <arg name="localization" default="lidar" doc="lidar: trolley_localization on both robots' LiDARs; truth: the simulator's truth + noise (debugging)"/>
  <arg name="rviz" default="false"/>
  <arg name="metrics" default="false" doc="run the metrics recorder (writes output_dir/metrics.json, ends the launch when done)"/>
  <arg name="metrics_required" default="true" doc="end the whole launch when the recorder is done"/>
  <arg name="record" default="false" doc="record a rosbag into output_dir/run.bag"/>
  <arg name="output_dir" default=""/>
  <arg name="goal_tolerance" default="0.3" doc="[m] around the scenario's goal"/>
  <arg name="wall_time_limit" default="0" doc="[s] of wall time after which the recorder aborts the run (0: 3 x the scenario's duration / real_time_factor + 120 s)"/>
  <arg name="pass_people" default="false" doc="true: people who can be passed at the social distance are passed (the behavior selector's /fsa/pass_people and the NMPC's people constraints /nmpc/people_avoidance, issue 19); false: the paper's yield and wait only"/>
  <arg name="allow_reverse" default="" doc="true|false: the planner's reverse manoeuvres (/hybrid_astar/allow_reverse); empty: as config/planner.yaml"/>
  <arg name="max_reverse_speed" default="" doc="[m/s] the NMPC's reverse speed limit (/nmpc/max_reverse_speed); empty: as config/nmpc.yaml"/>
  <arg name="clock_stall_timeout" default="20" doc="[s] of wall time without /clock advancing after which the recorder aborts the run (simulator dead)"/>

  <param name="/use_sim_time" value="true"/>
  <include file="$(dirname)/include/assembly.launch">
    <arg name="trolleys" value="$(arg trolleys)"/>
    <arg name="assembly_file" value="$(arg assembly_file)"/>
  </include>

  <!-- first, so that it runs (and writes metrics.json with the reason) even when a component's
       failure ends the launch while roslaunch is still starting the rest -->
  <node if="$(arg metrics)" pkg="trolley_bringup" type="metrics_recorder" name="metrics_recorder"
        required="$(arg metrics_required)" output="screen">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="map_file" value="$(arg map_file)"/>
    <param name="built_map" value="$(arg built_map)"/>
    <param name="maps_dir" value="$(dirname)/../maps"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="wall_time_limit" value="$(arg wall_time_limit)"/>
    <param name="clock_stall_timeout" value="$(arg clock_stall_timeout)"/>
    <param name="goal_tolerance" value="$(arg goal_tolerance)"/>
    <param name="send_goal" value="$(arg planner)"/>
    <param name="goal_from_path" value="$(arg tracking_path)"/>
    <param name="shutdown_on_done" value="$(arg metrics_required)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="leader_manager" args="manager" output="screen">
    <param name="num_worker_threads" value="8"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="follower_manager" args="manager" output="screen">
    <param name="num_worker_threads" value="4"/>
  </node>

  <include file="$(dirname)/include/sim.launch">
    <arg name="manager" value="leader_manager"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="mode" value="$(arg actuation)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="lidar_rings" value="$(arg lidar_rings)"/>
    <arg name="localization" value="$(arg localization)"/>
    <arg name="built_map" value="$(arg built_map)"/>
  </include>
  <group if="$(eval localization == 'lidar')">
    <include file="$(dirname)/include/localization.launch">
      <arg name="robot" value="leader"/>
      <arg name="manager" value="leader_manager"/>
      <arg name="initial_pose_topic" value="/leader/localization/sim_pose"/>
    </include>
    <include file="$(dirname)/include/localization.launch">
      <arg name="robot" value="follower"/>
      <arg name="manager" value="follower_manager"/>
      <arg name="initial_pose_topic" value="/follower/localization/sim_pose"/>
    </include>
  </group>
  <include file="$(dirname)/include/map_server.launch">
    <arg name="manager" value="leader_manager"/>
    <arg name="map_file" value="$(arg map_file)"/>
  </include>
  <include file="$(dirname)/include/description.launch">
    <arg name="joint_states" value="$(arg joint_states)"/>
  </include>

  <group if="$(eval actuation == 'driver')">
    <include file="$(dirname)/include/drive_emulator.launch">
      <arg name="robot" value="leader"/>
      <arg name="manager" value="leader_manager"/>
    </include>
    <include file="$(dirname)/include/drive_emulator.launch">
      <arg name="robot" value="follower"/>
      <arg name="manager" value="follower_manager"/>
    </include>
    <include file="$(dirname)/include/base_driver.launch">
      <arg name="robot" value="leader"/>
      <arg name="manager" value="leader_manager"/>
      <arg name="transport" value="udp"/>
    </include>
    <include file="$(dirname)/include/base_driver.launch">
      <arg name="robot" value="follower"/>
      <arg name="manager" value="follower_manager"/>
      <arg name="transport" value="udp"/>
    </include>
  </group>

  <include file="$(dirname)/include/ekf.launch">
    <arg name="manager" value="leader_manager"/>
  </include>
  <include file="$(dirname)/include/marker.launch">
    <arg name="manager" value="follower_manager"/>
  </include>
  <include file="$(dirname)/include/obstacles.launch">
    <arg name="manager" value="leader_manager"/>
  </include>
  <include file="$(dirname)/include/fsa.launch">
    <arg name="manager" value="leader_manager"/>
  </include>
  <include if="$(arg planner)" file="$(dirname)/include/planner.launch">
    <arg name="manager" value="leader_manager"/>
  </include>
  <include file="$(dirname)/include/nmpc.launch">
    <arg name="manager" value="leader_manager"/>
    <arg name="tracking_path" value="$(arg tracking_path)"/>
    <arg name="state_topic" value="$(arg nmpc_state_topic)"/>
  </include>
  <param name="/nmpc/v_max_leader" value="$(arg leader_v_max)"/>
  <param name="/nmpc/v_max_follower" value="$(arg follower_v_max)"/>
  <!-- issue 19: pass people or yield to them (both layers together), reverse manoeuvres -->
  <param name="/fsa/pass_people" value="$(arg pass_people)"/>
  <param name="/nmpc/people_avoidance" value="$(arg pass_people)"/>
  <param if="$(eval allow_reverse != '')" name="/hybrid_astar/allow_reverse" value="$(arg allow_reverse)"/>
  <param if="$(eval max_reverse_speed != '')" name="/nmpc/max_reverse_speed" value="$(arg max_reverse_speed)"/>

  <include if="$(arg rviz)" file="$(dirname)/rviz.launch"/>

  <node if="$(arg record)" pkg="rosbag" type="record" name="recorder"
        args="-O $(arg output_dir)/run.bag /sim/ground_truth /sim/pedestrians /sim/events /trolley/state /trolley/behavior /trolley/global_path /trolley/nmpc/status /trolley/obstacles /trolley/marker /leader/cmd_vel /follower/cmd_vel /leader/odom /follower/odom /tf /tf_static /map /diagnostics"/>
</launch>
