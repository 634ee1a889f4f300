<library path="lib/libtrolley_fsa_nodelet">
  <class name="trolley_fsa/FsaNodelet" type="trolley_fsa::FsaNodelet" base_class_type="nodelet::Nodelet">
    <description>Behavior selector: /trolley/obstacles, /trolley/state, /trolley/transport/status -> /trolley/behavior.</description>
  </class>
</library>
