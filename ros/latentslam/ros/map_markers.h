// The experience map as rviz markers (lslam-ros; OpenRatSLAM shows its map the same way): one
// marker of every experience as a point, one of the links as line segments, and one of the
// loop-closure links (those back to an older experience) drawn thicker in another colour.
#pragma once

#include <string>

#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include "latentslam/slam/experience_map.h"

namespace lslam::ros1 {

// Marker ids 0 (namespace "experiences", POINTS), 1 ("links", LINE_LIST), 2 ("loop_closures",
// LINE_LIST), in `frame_id` at `stamp`. The z of every point is `z`.
visualization_msgs::MarkerArray MapMarkers(const ExperienceMap& map, const std::string& frame_id,
                                           const ::ros::Time& stamp, double z = 0);

}  // namespace lslam::ros1
