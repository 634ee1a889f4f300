<launch>
  <!-- Global path planner (trolley_hybrid_astar/PlannerNodelet): Hybrid A* for the whole assembly.
       Subscribes /map, /trolley/state, /trolley/goal; serves the /trolley/transport action;
       publishes the latched /trolley/global_path. Needs /trolley/assembly (assembly.launch).
       Loads into an existing nodelet manager (arg manager) or, with standalone:=true, its own. -->
  <arg name="manager" default="trolley_manager"/>
  <arg name="standalone" default="false"/>
  <arg name="config" default="$(dirname)/../../config/planner.yaml"/>
  <arg name="time_budget" default="2.0" doc="planning time budget per request [s]"/>
  <arg name="position_tolerance" default="0.3" doc="default goal tolerance [m]"/>

  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="trolley_common" type="spawn_nodelet" name="hybrid_astar" output="screen"
        args="trolley_hybrid_astar/PlannerNodelet $(arg manager)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="time_budget" value="$(arg time_budget)"/>
    <param name="position_tolerance" value="$(arg position_tolerance)"/>
  </node>
</launch>
