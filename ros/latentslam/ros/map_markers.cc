#include "latentslam/ros/map_markers.h"

namespace lslam::ros1 {
namespace {

visualization_msgs::Marker Base(int id, const char* ns, int type, const std::string& frame_id, const ::ros::Time& stamp,
                                float r, float g, float b, double width) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame_id;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1;
  m.scale.x = width;
  m.scale.y = width;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = 1;
  return m;
}

geometry_msgs::Point Point(const Pose2& p, double z) {
  geometry_msgs::Point q;
  q.x = p.x;
  q.y = p.y;
  q.z = z;
  return q;
}

}  // namespace

visualization_msgs::MarkerArray MapMarkers(const ExperienceMap& map, const std::string& frame_id,
                                           const ::ros::Time& stamp, double z) {
  using visualization_msgs::Marker;
  Marker nodes = Base(0, "experiences", Marker::POINTS, frame_id, stamp, 0.1f, 0.3f, 0.9f, 0.08);
  Marker links = Base(1, "links", Marker::LINE_LIST, frame_id, stamp, 0.5f, 0.5f, 0.5f, 0.02);
  Marker closures = Base(2, "loop_closures", Marker::LINE_LIST, frame_id, stamp, 0.6f, 0.2f, 0.8f, 0.06);
  const auto& e = map.experiences();
  for (const Experience& x : e) nodes.points.push_back(Point(x.pose, z));
  for (const ExperienceLink& l : map.links()) {
    // A link made by moving on points to a new experience; one back to an older one closed a loop.
    Marker& m = l.to < l.from ? closures : links;
    m.points.push_back(Point(e[size_t(l.from)].pose, z));
    m.points.push_back(Point(e[size_t(l.to)].pose, z));
  }
  visualization_msgs::MarkerArray a;
  a.markers = {nodes, links, closures};
  return a;
}

}  // namespace lslam::ros1
