<library path="lib/libtrolley_sim_nodelet">
  <class name="trolley_sim/SimNodelet" type="trolley_sim::SimNodelet" base_class_type="nodelet::Nodelet">
    <description>Headless trolley simulator: /clock, physics, localization, LiDAR, people, events.</description>
  </class>
</library>
