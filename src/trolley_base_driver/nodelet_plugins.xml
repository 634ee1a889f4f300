<library path="lib/libtrolley_base_driver_nodelet">
  <class name="trolley_base_driver/BaseDriverNodelet" type="trolley::base_driver::BaseDriverNodelet"
         base_class_type="nodelet::Nodelet">
    <description>CANopen CiA 402 chassis driver: cmd_vel in, odom + tf + diagnostics out.</description>
  </class>
  <class name="trolley_base_driver/DriveEmulatorNodelet" type="trolley::base_driver::DriveEmulatorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Two emulated CiA 402 wheel drives behind a CAN transport (wheel interface of the simulator).</description>
  </class>
</library>
