<!-- lslam-ros on a MAVROS drone (docs/ros.md):
       roslaunch latentslam lslam.launch image:=/camera/image_raw out:=$HOME/maps/today
     Any SLAM config key can be set below as a private parameter, e.g.
       <param name="experience_map/closure_gate_m" value="1.5"/> -->
<launch>
  <arg name="image" default="/camera/image_raw"/>
  <arg name="compressed" default="false"/>
  <arg name="odom" default="/mavros/local_position/odom"/>
  <arg name="commands" default=""/>
  <arg name="config" default=""/>
  <arg name="model" default=""/>
  <arg name="view_cells" default="latent"/>
  <arg name="out" default=""/>
  <arg name="load_map" default=""/>
  <node pkg="latentslam" type="lslam-ros" name="lslam" output="screen" required="true">
    <param name="image_topic" value="$(arg image)"/>
    <param name="compressed" value="$(arg compressed)"/>
    <param name="odom_topic" value="$(arg odom)"/>
    <param name="commands_topic" value="$(arg commands)"/>
    <param name="config" value="$(arg config)"/>
    <param name="model" value="$(arg model)"/>
    <param name="view_cells" value="$(arg view_cells)"/>
    <param name="out" value="$(arg out)"/>
    <param name="load_map" value="$(arg load_map)"/>
  </node>
</launch>
