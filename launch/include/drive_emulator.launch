<launch>
  <!-- Two emulated CiA 402 wheel drives of one robot behind the UDP gateway transport: the simulator
       drives its wheels through them (/<robot>/wheels/command out, /<robot>/wheels/state in), and the
       real base driver talks CANopen to them. The drives supervise the driver as configured by it
       (consumer heartbeat 0x1016, RPDO deadline 0x1400:5, 0x6007 quick stop): without it they stop.
       Fault injection on sim time: /<robot>_drive_emulator/inject_fault (std_msgs/String), e.g.
       "can_loss fraction=0.3 duration=2.0", "latency delay=0.05 duration=2.0", "emcy code=0x2310",
       "heartbeat_loss duration=1.5" (grammar and expected outcomes: src/trolley_base_driver/README.md);
       legacy /<robot>_drive_emulator/inject: "fault left 0x2310", "dropout right 1.0", "powerloss left 0.5". -->
  <arg name="robot" default="leader"/>
  <arg name="manager" default="trolley_manager"/>
  <arg name="standalone" default="false"/>
  <arg name="transport" default="udp"/>                 <!-- udp | socketcan (e.g. on vcan0) -->
  <arg name="can_interface" default="vcan0"/>
  <arg name="local_host" default="0.0.0.0"/>           <!-- the gateway's own address (bind) -->
  <arg name="driver_host" default="127.0.0.1"/>         <!-- where the base driver listens -->
  <arg name="driver_port" default="$(eval 20001 if robot == 'leader' else 20011)"/>
  <arg name="emulator_port" default="$(eval 20002 if robot == 'leader' else 20012)"/>
  <arg name="config" default="$(dirname)/../../config/base_driver.yaml"/>
  <arg name="_mgr" value="$(eval robot + '_drive_emulator_manager' if standalone else manager)"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg _mgr)" args="manager" output="screen"/>
  <node pkg="trolley_common" type="spawn_nodelet" name="$(arg robot)_drive_emulator" output="screen"
        args="trolley_base_driver/DriveEmulatorNodelet $(arg _mgr)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="transport" value="$(arg transport)"/>
    <param name="socketcan/interface" value="$(arg can_interface)"/>
    <param name="udp/local_host" value="$(arg local_host)"/>
    <param name="udp/local_port" value="$(arg emulator_port)"/>
    <param name="udp/remote_host" value="$(arg driver_host)"/>
    <param name="udp/remote_port" value="$(arg driver_port)"/>
    <remap from="wheels/command" to="$(arg robot)/wheels/command"/>
    <remap from="wheels/state" to="$(arg robot)/wheels/state"/>
  </node>
</launch>
