# The ROS 1 side of lslam-ros: message conversions and the experience map as rviz markers. Built
# only where Debian's ROS 1 packages are installed (tools/install-deps.sh installs them); without
# them the rest of the project builds as before and lslam-ros is skipped with a message.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ROSCPP IMPORTED_TARGET roscpp)
find_program(ROSCORE_PROGRAM roscore)
find_program(ROSBAG_PROGRAM rosbag)
if(NOT ROSCPP_FOUND OR NOT ROSCORE_PROGRAM OR NOT ROSBAG_PROGRAM)
  message(STATUS "ROS 1 (roscpp, roscore, rosbag) not found: lslam-ros is not built")
  set(LSLAM_HAVE_ROS OFF PARENT_SCOPE)
  return()
endif()
set(LSLAM_HAVE_ROS ON PARENT_SCOPE)

add_library(latentslam_ros STATIC latentslam/ros/conversions.cc latentslam/ros/frame_intake.cc
            latentslam/ros/map_markers.cc latentslam/ros/parameters.cc latentslam/ros/slam_node.cc)
target_include_directories(latentslam_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(latentslam_ros PUBLIC PkgConfig::ROSCPP latentslam_core
                      PRIVATE opencv_imgcodecs opencv_imgproc spdlog::spdlog)
lslam_warnings(latentslam_ros)
# A bag as a recording for lslam-import (an importer: not in the node).
add_library(latentslam_ros_bag STATIC latentslam/ros/bag_recording.cc)
target_link_libraries(latentslam_ros_bag PUBLIC latentslam_ros latentslam_import)
lslam_warnings(latentslam_ros_bag)
