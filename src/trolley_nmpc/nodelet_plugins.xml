<library path="lib/libtrolley_nmpc_nodelet">
  <class name="trolley_nmpc/NmpcNodelet" type="trolley_nmpc::NmpcNodelet" base_class_type="nodelet::Nodelet">
    <description>Collaborative NMPC: /trolley/state + /trolley/global_path -> /leader/cmd_vel, /follower/cmd_vel.</description>
  </class>
  <class name="trolley_nmpc/TrackingPathPublisherNodelet" type="trolley_nmpc::TrackingPathPublisherNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Publishes the paper's tracking reference path, latched, on /trolley/global_path.</description>
  </class>
</library>
