<!-- The simulated world alone, for robots whose stacks run elsewhere (leader.launch and follower.launch
     on their own computers, with use_sim_time:=true transport:=udp): the simulator (/clock, truth,
     both LiDARs, both localizations) and, as the Ethernet-CAN gateway on each robot's own network,
     each robot's two emulated drives behind the UDP gateway format, bound to that robot's gateway
     address and talking to that robot's base driver. Optionally the metrics recorder (sends the
     scenario's goal, writes output_dir/metrics.json, ends this launch when done) and rviz.
     No robot stack here: no map server, no drivers, no EKF, planners or marker extractor.
     scripts/two-machine runs it in the "world" network namespace of its two-machine test bed.
     Example (the world's machine; ROS_MASTER_URI = the leader's master):
       roslaunch launch/sim_world.launch scenario:=narrow_space map:=narrow_space trolleys:=5 \
         leader_gateway:=10.77.1.2 leader_driver_host:=10.77.1.1 follower_gateway:=10.77.2.2 \
         follower_driver_host:=10.77.2.1 metrics:=true output_dir:=/tmp/run -->
<launch>
  <arg name="scenario" default="narrow_space" doc="config/scenarios/SCENARIO.yaml (and the run's name)"/>
  <arg name="scenario_file" default="$(dirname)/../config/scenarios/$(arg scenario).yaml"/>
  <arg name="map" default="narrow_space" doc="maps/MAP.yaml (the scenario's map, as the leader's map server)"/>
  <arg name="map_file" default="$(dirname)/../maps/$(arg map).yaml"/>
  <arg name="trolleys" default="5" doc="number of trolleys N (the scenario's trolley_count; same as the robots')"/>
  <arg name="assembly_file" default="$(dirname)/../config/assembly.yaml"/>
  <arg name="load_assembly" default="true" doc="load /trolley/assembly here too (the same file and N as the robots)"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="lockstep" default="true" doc="sim time waits for each NMPC cycle and each live driver's odometry"/>
  <arg name="lidar_rings" default="16"/>
  <arg name="manager" default="world_manager"/>
  <!-- the gateways: the emulated drives of each robot listen on gateway:gateway_port and send to the
       robot's base driver at driver_host:driver_port (launch/include/drive_emulator.launch) -->
  <arg name="leader_gateway" default="0.0.0.0" doc="the leader's gateway address (bind)"/>
  <arg name="leader_gateway_port" default="20002"/>
  <arg name="leader_driver_host" default="127.0.0.1" doc="the leader computer's address"/>
  <arg name="leader_driver_port" default="20001"/>
  <arg name="follower_gateway" default="0.0.0.0" doc="the follower's gateway address (bind)"/>
  <arg name="follower_gateway_port" default="20012"/>
  <arg name="follower_driver_host" default="127.0.0.1" doc="the follower computer's address"/>
  <arg name="follower_driver_port" default="20011"/>
  <arg name="follower_sensors" default="" doc="prefix of the follower's simulated cloud and localization (e.g. /world: /world/follower/lidar/points), for a relay on the follower's computer, so that they reach the leader over the robots' link as on the robots (scripts/two-machine)"/>
  <arg name="rviz" default="false"/>
  <arg name="metrics" default="false" doc="run the metrics recorder (writes output_dir/metrics.json, ends the launch when done)"/>
  <arg name="output_dir" default=""/>
  <arg name="goal_tolerance" default="0.3" doc="[m] around the scenario's goal"/>
  <arg name="wall_time_limit" default="0" doc="[s] (0: 3 x the scenario's duration / real_time_factor + 120 s)"/>
  <arg name="clock_stall_timeout" default="20"/>
  <arg name="record" default="false" doc="record a rosbag into output_dir/run.bag"/>

  <param name="/use_sim_time" value="true"/>
  <include if="$(arg load_assembly)" file="$(dirname)/include/assembly.launch">
    <arg name="trolleys" value="$(arg trolleys)"/>
    <arg name="assembly_file" value="$(arg assembly_file)"/>
  </include>

  <node if="$(arg metrics)" pkg="trolley_bringup" type="metrics_recorder" name="metrics_recorder"
        required="true" output="screen">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="map_file" value="$(arg map_file)"/>
    <param name="maps_dir" value="$(dirname)/../maps"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="wall_time_limit" value="$(arg wall_time_limit)"/>
    <param name="clock_stall_timeout" value="$(arg clock_stall_timeout)"/>
    <param name="goal_tolerance" value="$(arg goal_tolerance)"/>
    <param name="send_goal" value="true"/>
    <param name="shutdown_on_done" value="true"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen">
    <param name="num_worker_threads" value="4"/>
  </node>
  <include file="$(dirname)/include/sim.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="mode" value="driver"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="lidar_rings" value="$(arg lidar_rings)"/>
    <arg name="follower_points_topic" value="$(arg follower_sensors)/follower/lidar/points"/>
    <arg name="follower_pose_topic" value="$(arg follower_sensors)/follower/localization/pose"/>
  </include>
  <include file="$(dirname)/include/drive_emulator.launch">
    <arg name="robot" value="leader"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="local_host" value="$(arg leader_gateway)"/>
    <arg name="emulator_port" value="$(arg leader_gateway_port)"/>
    <arg name="driver_host" value="$(arg leader_driver_host)"/>
    <arg name="driver_port" value="$(arg leader_driver_port)"/>
  </include>
  <include file="$(dirname)/include/drive_emulator.launch">
    <arg name="robot" value="follower"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="local_host" value="$(arg follower_gateway)"/>
    <arg name="emulator_port" value="$(arg follower_gateway_port)"/>
    <arg name="driver_host" value="$(arg follower_driver_host)"/>
    <arg name="driver_port" value="$(arg follower_driver_port)"/>
  </include>

  <include if="$(arg rviz)" file="$(dirname)/rviz.launch"/>

  <node if="$(arg record)" pkg="rosbag" type="record" name="recorder"
        args="-O $(arg output_dir)/run.bag /sim/ground_truth /sim/events /trolley/state /trolley/behavior /trolley/nmpc/status /trolley/marker /leader/cmd_vel /follower/cmd_vel /leader/odom /follower/odom /diagnostics"/>
</launch>
