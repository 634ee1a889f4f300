<library path="lib/libtrolley_localization_nodelet">
  <class name="trolley_localization/LocalizationNodelet" type="trolley_localization::LocalizationNodelet"
         base_class_type="nodelet::Nodelet">
    <description>LiDAR localization of one robot on the 2D map (MCL + scan-to-map refinement), AMCL-compatible
      topics and tf.</description>
  </class>
</library>
