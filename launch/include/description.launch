<launch>
  <!-- Robot descriptions: /leader/robot_description and /follower/robot_description from urdf/,
       one robot_state_publisher per robot (tf <robot>/base_link -> lidar, marker, wheels, gripper),
       and trolley_description/joint_state_bridge feeding each one's <robot>/joint_states
       (wheel angles from /<robot>/wheels/state, gripper angle = -phi from /trolley/state).
       No nodelets here: `manager` and `standalone` are accepted for uniform composition only. -->
  <arg name="manager" default="trolley_manager"/>
  <arg name="standalone" default="false"/>
  <arg name="leader" default="true" doc="describe the leader (leader.launch / sim)"/>
  <arg name="follower" default="true" doc="describe the follower (follower.launch / sim)"/>
  <arg name="publish_frequency" default="20.0" doc="robot_state_publisher rate of the moving joints [Hz]"/>
  <arg name="joint_state_rate" default="10.0" doc="joint_state_bridge rate [Hz]"/>
  <arg name="joint_states" default="true" doc="false: no joint_state_bridge, so only the fixed frames (LiDAR, marker, gripper mount) are published and rviz draws the wheels without transforms; for headless benchmarks"/>

  <group if="$(arg leader)" ns="leader">
    <param name="robot_description" textfile="$(dirname)/../../urdf/leader.urdf"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
      <param name="publish_frequency" value="$(arg publish_frequency)"/>
    </node>
    <node if="$(arg joint_states)" pkg="trolley_description" type="joint_state_bridge" name="joint_state_bridge" output="screen">
      <param name="robot" value="leader"/>
      <param name="rate" value="$(arg joint_state_rate)"/>
    </node>
  </group>

  <group if="$(arg follower)" ns="follower">
    <param name="robot_description" textfile="$(dirname)/../../urdf/follower.urdf"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
      <param name="publish_frequency" value="$(arg publish_frequency)"/>
    </node>
    <node if="$(arg joint_states)" pkg="trolley_description" type="joint_state_bridge" name="joint_state_bridge" output="screen">
      <param name="robot" value="follower"/>
      <param name="rate" value="$(arg joint_state_rate)"/>
    </node>
  </group>
</launch>
