<launch>
  <!-- Chassis driver of one robot: /<robot>/cmd_vel in; /<robot>/odom, tf <robot>/odom -> <robot>/base_link,
       /diagnostics out; e-stop topic and service /<robot>/e_stop. Transport: udp (Ethernet-CAN gateway or
       the drive emulator) or socketcan. The driver is the bus master: it sends its heartbeat and has the
       drives quick-stop on their own when it goes silent. Any bad parameter (string, NaN, wrong type) or a
       UDP port already taken by another instance: FATAL naming it, and the nodelet does not load. -->
  <arg name="robot" default="leader"/>                  <!-- leader | follower: frame prefix and topic namespace -->
  <arg name="manager" default="trolley_manager"/>       <!-- nodelet manager to load into -->
  <arg name="standalone" default="false"/>              <!-- true: start an own manager -->
  <arg name="transport" default="udp"/>                 <!-- udp | socketcan -->
  <arg name="can_interface" default="can0"/>            <!-- socketcan interface -->
  <arg name="gateway_host" default="127.0.0.1"/>        <!-- UDP gateway (or emulator) address -->
  <arg name="driver_port" default="$(eval 20001 if robot == 'leader' else 20011)"/>    <!-- our UDP port -->
  <arg name="emulator_port" default="$(eval 20002 if robot == 'leader' else 20012)"/>  <!-- gateway UDP port -->
  <arg name="config" default="$(dirname)/../../config/base_driver.yaml"/>
  <arg name="_mgr" value="$(eval robot + '_base_driver_manager' if standalone else manager)"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg _mgr)" args="manager" output="screen"/>
  <node pkg="trolley_common" type="spawn_nodelet" name="$(arg robot)_base_driver" output="screen"
        args="trolley_base_driver/BaseDriverNodelet $(arg _mgr)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="transport" value="$(arg transport)"/>
    <param name="socketcan/interface" value="$(arg can_interface)"/>
    <param name="udp/local_host" value="0.0.0.0"/>
    <param name="udp/local_port" value="$(arg driver_port)"/>
    <param name="udp/remote_host" value="$(arg gateway_host)"/>
    <param name="udp/remote_port" value="$(arg emulator_port)"/>
    <remap from="cmd_vel" to="$(arg robot)/cmd_vel"/>
    <remap from="odom" to="$(arg robot)/odom"/>
    <remap from="e_stop" to="$(arg robot)/e_stop"/>
  </node>
</launch>
