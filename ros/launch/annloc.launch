<!-- annloc_node with a map_server map and the CSAIL parameters.
       export ROS_PACKAGE_PATH=$PWD/build/release/ros:$ROS_PACKAGE_PATH
       roslaunch annloc annloc.launch map_file:=$PWD/map.yaml model:=$PWD/model
     Without map_file the node waits for a latched nav_msgs/OccupancyGrid on
     /map (e.g. from map_server). Play a bag made by `annloc bag from-carmen`
     with `rosbag play -\-clock BAG` (use_sim_time is set below). -->
<launch>
  <arg name="map_file" default=""/>
  <arg name="method" default="hybrid"/>
  <arg name="model" default=""/>
  <arg name="params" default="$(find annloc)/config/csail.yaml"/>
  <arg name="use_sim_time" default="true"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <node name="annloc_node" pkg="annloc" type="annloc_node" output="screen">
    <rosparam file="$(arg params)" command="load"/>
    <param name="method" value="$(arg method)"/>
    <param name="map_file" value="$(arg map_file)" if="$(eval map_file != '')"/>
    <param name="model" value="$(arg model)" if="$(eval model != '')"/>
  </node>
</launch>
