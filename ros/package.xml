<?xml version="1.0"?>
<!-- Lets roslaunch and rospack find lslam-ros and its launch file once installed
     (docs/ros.md); latentslam itself is built with CMake, not catkin. -->
<package format="2">
  <name>latentslam</name>
  <version>0.1.0</version>
  <description>Bio-inspired SLAM with learned place descriptors: the lslam-ros node.</description>
  <maintainer email="latentslam@example.org">latentslam developers</maintainer>
  <license>MIT</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>std_srvs</depend>
</package>
