<!-- rviz with the project's configuration. On a machine other than the robots', first set
     ROS_MASTER_URI=http://<leader>:11311 and ROS_IP=<this machine>; rviz loads the robot models
     from the master's /leader/robot_description and /follower/robot_description. -->
<launch>
  <arg name="config" default="$(find trolley_bringup)/rviz/trolley.rviz"/>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)" output="log"/>
</launch>
