<library path="lib/libtrolley_ekf_nodelet">
  <class name="trolley_ekf/EkfNodelet" type="trolley_ekf::EkfNodelet" base_class_type="nodelet::Nodelet">
    <description>Asynchronous EKF of the trolley assembly: publishes /trolley/state, tf map->assembly and diagnostics.</description>
  </class>
</library>
