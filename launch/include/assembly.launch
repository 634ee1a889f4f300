<!-- The shared assembly parameters (config/assembly.yaml) under /trolley/assembly.
     Every component reads the number of trolleys, l = kappa(N) and the dimensions from here. -->
<launch>
  <arg name="trolleys" default="3" doc="number of nested trolleys N (l = kappa(N) from the table)"/>
  <arg name="assembly_file" default="$(dirname)/../../config/assembly.yaml"/>
  <rosparam command="load" file="$(arg assembly_file)" ns="/trolley/assembly"/>
  <param name="/trolley/assembly/trolley_count" value="$(arg trolleys)" type="int"/>
</launch>
