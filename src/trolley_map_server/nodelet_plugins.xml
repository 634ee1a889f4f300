<library path="lib/libtrolley_map_server_nodelet">
  <class name="trolley_map_server/MapServerNodelet" type="trolley_map_server::MapServerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Publishes a map_server-format map (YAML + PGM/PPM) latched on /map and /map_metadata and serves static_map.</description>
  </class>
</library>
