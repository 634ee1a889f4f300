<library path="lib/libtrolley_marker_detect_nodelet">
  <class name="trolley_marker_detect/MarkerDetectNodelet" type="trolley_marker_detect::MarkerDetectNodelet"
         base_class_type="nodelet::Nodelet">
    <description>
      Leader marker extractor: subscribes the follower's LiDAR cloud (and optionally /trolley/state
      for a prediction), publishes the leader's position in follower/base_link on /trolley/marker.
    </description>
  </class>
</library>
