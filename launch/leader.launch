<!-- The leader robot (real hardware). Runs the ROS master's side of the system, as in the paper:
     the leader's chassis driver, the map, the robot description, and the centralized components
     (EKF, obstacle detector, behavior selector, Hybrid A* planner, NMPC) in one nodelet manager.
     Localization (/leader/localization/pose, /follower/localization/pose in `map`) and the Ouster
     driver (/leader/lidar/points, frame leader/lidar) come from the robot's own stack.
     Example: roslaunch launch/leader.launch trolleys:=5 map:=narrow_space can_interface:=can0 -->
<launch>
  <arg name="trolleys" default="5" doc="number of nested trolleys N"/>
  <arg name="map" default="narrow_space" doc="maps/MAP.yaml"/>
  <arg name="map_file" default="$(dirname)/../maps/$(arg map).yaml" doc="any map_server YAML"/>
  <arg name="transport" default="socketcan" doc="socketcan | udp (Ethernet-CAN gateway)"/>
  <arg name="can_interface" default="can0"/>
  <arg name="gateway_host" default="192.168.1.10" doc="udp: the gateway's address"/>
  <arg name="gateway_port" default="20002" doc="udp: the gateway's UDP port"/>
  <arg name="driver_port" default="20001" doc="udp: the driver's own UDP port (where the gateway sends)"/>
  <arg name="odom_timeout" default="0.12" doc="[s] the EKF's odometry timeout here (config/ekf.yaml: 0.5): the follower's odometry crosses the robots' link, and the leader must notice a dead link when the follower's cmd_vel watchdog (config/base_driver.yaml cmd_timeout 0.12 s) stops the follower; the follower's odometry arrives 0.02-0.06 s old, and the NMPC stops at once on the invalid state, so both stops start within 0.03 s; the odometry's age just before the next one arrives reached 0.11 s on the bed: shorter trips on jitter, and a trip here stops both robots (README, deployment)"/>
  <arg name="link_patience" default="30.0" doc="[s] /trolley/state stale or invalid (the robots' link down, the follower rebooting) this long: the transport is ABORTED (NO_STATE, 'link to the follower lost for N s'); 0: wait for ever (config/planner.yaml)"/>
  <arg name="use_sim_time" default="false" doc="true: run on /clock (the simulator: scripts/two-machine, launch/sim_world.launch)"/>
  <arg name="driver_config" default="$(dirname)/../config/base_driver.yaml" doc="node ids, counts, gear, polarity"/>
  <arg name="planners" default="true" doc="run the centralized planners here (false: on another computer)"/>
  <arg name="leader_v_max" default="0.6" doc="[m/s]"/>
  <arg name="follower_v_max" default="0.7" doc="[m/s]"/>
  <arg name="localization" default="lidar" doc="lidar: trolley_localization on the leader's OS1 (/leader/localization/pose, tf map->leader/odom); none: bring your own localizer"/>

  <param if="$(arg use_sim_time)" name="/use_sim_time" value="true"/>
  <include file="$(dirname)/include/assembly.launch">
    <arg name="trolleys" value="$(arg trolleys)"/>
  </include>
  <node pkg="nodelet" type="nodelet" name="leader_manager" args="manager" output="screen">
    <param name="num_worker_threads" value="8"/>
  </node>

  <include file="$(dirname)/include/base_driver.launch">
    <arg name="robot" value="leader"/>
    <arg name="manager" value="leader_manager"/>
    <arg name="transport" value="$(arg transport)"/>
    <arg name="can_interface" value="$(arg can_interface)"/>
    <arg name="gateway_host" value="$(arg gateway_host)"/>
    <arg name="emulator_port" value="$(arg gateway_port)"/>
    <arg name="driver_port" value="$(arg driver_port)"/>
    <arg name="config" value="$(arg driver_config)"/>
  </include>
  <include file="$(dirname)/include/description.launch">
    <arg name="follower" value="false"/>
  </include>
  <include if="$(eval localization == 'lidar')" file="$(dirname)/include/localization.launch">
    <arg name="robot" value="leader"/>
    <arg name="manager" value="leader_manager"/>
  </include>

  <group if="$(arg planners)">
    <include file="$(dirname)/include/map_server.launch">
      <arg name="manager" value="leader_manager"/>
      <arg name="map_file" value="$(arg map_file)"/>
    </include>
    <include file="$(dirname)/include/ekf.launch">
      <arg name="manager" value="leader_manager"/>
    </include>
    <param name="/trolley_ekf/odom_timeout" value="$(arg odom_timeout)"/>
    <include file="$(dirname)/include/obstacles.launch">
      <arg name="manager" value="leader_manager"/>
    </include>
    <include file="$(dirname)/include/fsa.launch">
      <arg name="manager" value="leader_manager"/>
    </include>
    <include file="$(dirname)/include/planner.launch">
      <arg name="manager" value="leader_manager"/>
    </include>
    <param name="/hybrid_astar/link_patience" value="$(arg link_patience)"/>
    <include file="$(dirname)/include/nmpc.launch">
      <arg name="manager" value="leader_manager"/>
    </include>
    <param name="/nmpc/v_max_leader" value="$(arg leader_v_max)"/>
    <param name="/nmpc/v_max_follower" value="$(arg follower_v_max)"/>
  </group>
</launch>
