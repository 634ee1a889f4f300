<library path="lib/libtrolley_hybrid_astar_nodelet">
  <class name="trolley_hybrid_astar/PlannerNodelet" type="trolley_hybrid_astar::PlannerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Hybrid A* global planner of the trolley assembly: /trolley/transport action,
      /trolley/goal forwarding, latched /trolley/global_path.</description>
  </class>
</library>
