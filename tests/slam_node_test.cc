// lslam-ros's node (ros/slam_node.h) driven without a roscore: the tiny lab flight's frames and
// odometry as real sensor_msgs/Image and nav_msgs/Odometry messages into its intake, a real
// runtime (template view cells) as its mapping, and recorders as its publishers. It must publish
// a pose, a transform, a view cell and a latency per frame, the map's markers by stamp period,
// map the frames as the frame loop maps them directly, and answer ~save_map.
#include "latentslam/ros/slam_node.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <boost/make_shared.hpp>

#include "lab_fixture.h"
#include "latentslam/io/flight.h"
#include "latentslam/slam/frame_loop.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/slam/template_view_cells.h"
#include "latentslam/source/flight_source.h"
#include "latentslam/util/errors.h"

namespace lslam::ros1 {
namespace {

SlamConfig TemplateConfig() {
  SlamConfig c;
  c.view_cells.kind = ViewCellKind::kTemplate;
  return c;
}

// The runtime and loop a node maps with, as lslam-run sets them up for template view cells.
struct Runtime {
  SlamConfig config = TemplateConfig();
  SlamRuntime runtime{config, std::make_unique<TemplateViewCells>(config.view_cells.templates)};
  FrameLoop loop{runtime, config.visual_odometry};
};

// What the node published.
struct Published {
  std::vector<geometry_msgs::PoseStamped> poses;
  std::vector<tf2_msgs::TFMessage> tf;
  std::vector<int> view_cells;
  size_t latencies = 0;
  std::vector<visualization_msgs::MarkerArray> markers;
  NodeOutputs Outputs() {
    return {[this](const auto& m) { poses.push_back(m); }, [this](const auto& m) { tf.push_back(m); },
            [this](const auto& m) { view_cells.push_back(m.data); }, [this](const auto&) { ++latencies; },
            [this](const auto& m) { markers.push_back(m); }};
  }
};

sensor_msgs::ImageConstPtr ImageMessage(const Frame& f, uint32_t seq) {
  auto m = boost::make_shared<sensor_msgs::Image>();
  m->header.stamp.fromSec(1000 + f.timestamp);
  m->header.seq = seq;
  m->height = uint32_t(f.rgb.rows);
  m->width = uint32_t(f.rgb.cols);
  m->encoding = "rgb8";
  m->step = uint32_t(f.rgb.cols * 3);
  m->data.assign(f.rgb.data, f.rgb.data + f.rgb.total() * 3);
  return m;
}

nav_msgs::OdometryConstPtr OdometryMessage(const Frame& f, uint32_t seq) {
  auto m = boost::make_shared<nav_msgs::Odometry>();
  m->header.stamp.fromSec(1000 + f.timestamp);
  m->header.seq = seq;
  m->pose.pose.position.x = (*f.odometry)[0];
  m->pose.pose.position.y = (*f.odometry)[1];
  m->pose.pose.position.z = (*f.odometry)[2];
  m->pose.pose.orientation.z = std::sin((*f.odometry)[3] / 2);
  m->pose.pose.orientation.w = std::cos((*f.odometry)[3] / 2);
  return m;
}

NodeParameters Parameters() {
  NodeParameters p;
  p.image_topic = "/camera/image_raw";
  p.save_every = "0";
  p.markers_period_s = 5.0;
  return p;
}

TEST(SlamNodeTest, PublishesEveryFrameAndMapsAsTheFrameLoopDoes) {
  ::ros::Time::init();
  // The same frames through the frame loop directly, as lslam-run maps them.
  Runtime direct;
  std::vector<Frame> frames;
  {
    auto source = OpenFlightSource(testing::TinyLabFlight().string());
    Frame f;
    while (source->Next(f)) {
      direct.loop.Process(f);
      frames.push_back(f);
      frames.back().rgb = f.rgb.clone();
    }
  }
  Runtime through_node;
  Published out;
  int saves = 0;
  NodeMapping mapping{[&](const Frame& f) { return through_node.loop.Process(f); },
                      [&]() -> const ExperienceMap& { return through_node.runtime.experience_map(); },
                      [&] { return ++saves > 0; }, "maps/x/map.json"};
  SlamNode node(Parameters(), 0, mapping, out.Outputs());
  // Odometry first at each stamp, as a bag does; spun every 10 frames, as the node's loop is.
  size_t mapped = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    node.intake().OnOdometry(OdometryMessage(frames[i], uint32_t(i + 1)));
    node.intake().OnImage(ImageMessage(frames[i], uint32_t(i + 1)));
    if (i % 10 == 9) mapped += node.SpinOnce(0);
  }
  mapped += node.Finish();
  ASSERT_EQ(mapped, frames.size());
  EXPECT_EQ(node.frames(), int64_t(frames.size()));
  ASSERT_EQ(out.poses.size(), frames.size());
  EXPECT_EQ(out.tf.size(), frames.size());
  EXPECT_EQ(out.latencies, frames.size());
  EXPECT_EQ(out.poses.front().header.frame_id, "map");
  EXPECT_EQ(out.tf.front().transforms.at(0).child_frame_id, "odom");
  EXPECT_DOUBLE_EQ(out.poses.back().header.stamp.toSec(), ros::Time(1000 + frames.back().timestamp).toSec());
  // The same map as the frame loop's own.
  EXPECT_EQ(through_node.runtime.view_cells().size(), direct.runtime.view_cells().size());
  EXPECT_EQ(through_node.runtime.experience_map().experiences().size(),
            direct.runtime.experience_map().experiences().size());
  EXPECT_EQ(through_node.runtime.experience_map().links().size(), direct.runtime.experience_map().links().size());
  EXPECT_EQ(*std::max_element(out.view_cells.begin(), out.view_cells.end()) + 1,
            through_node.runtime.view_cells().size());
  // Markers at the first frame, then at each frame 5 s of stamps or more after the last markers,
  // and once more at the end.
  size_t due = 1;
  double last = -1e300;
  for (const Frame& f : frames) {
    const double stamp = ros::Time(1000 + f.timestamp).toSec();
    if (stamp - last >= 5.0) last = stamp, ++due;
  }
  EXPECT_EQ(out.markers.size(), due);
  EXPECT_GE(due, 4u) << "the tiny flight spans more than 15 s";
  EXPECT_EQ(out.markers.back().markers.at(0).points.size(), through_node.runtime.experience_map().experiences().size());
  const nlohmann::json sync = node.SyncSummary();
  EXPECT_EQ(sync["images"], frames.size());
  for (const char* k : {"missed_images", "missed_odometry", "unpaired_images", "dropped_behind"})
    EXPECT_EQ(sync[k], 0) << k;

  // ~save_map: saved and answered with the map's size, markers published.
  std_srvs::Trigger::Request request;
  std_srvs::Trigger::Response response;
  const size_t markers_before = out.markers.size();
  ASSERT_TRUE(node.OnSaveMap(request, response));
  EXPECT_TRUE(response.success);
  EXPECT_EQ(response.message,
            "maps/x/map.json: " + std::to_string(through_node.runtime.experience_map().experiences().size()) +
                " experiences");
  EXPECT_EQ(saves, 1);
  EXPECT_EQ(out.markers.size(), markers_before + 1);
}

TEST(SlamNodeTest, SaveMapWithoutAnOutFolderSaysSo) {
  ::ros::Time::init();
  Runtime r;
  Published out;
  SlamNode node(Parameters(), 0,
                {[&](const Frame& f) { return r.loop.Process(f); },
                 [&]() -> const ExperienceMap& { return r.runtime.experience_map(); }, [] { return false; }, ""},
                out.Outputs());
  std_srvs::Trigger::Request request;
  std_srvs::Trigger::Response response;
  ASSERT_TRUE(node.OnSaveMap(request, response));
  EXPECT_FALSE(response.success);
  EXPECT_EQ(response.message, "no ~out folder to save into");
  EXPECT_TRUE(out.markers.empty());
}

TEST(SlamNodeTest, ABadSaveEveryIsAConfigErrorNamingIt) {
  NodeParameters p = Parameters();
  p.save_every = "often";
  Published out;
  Runtime r;
  EXPECT_THROW(
      SlamNode(p, 0,
               {[&](const Frame& f) { return r.loop.Process(f); },
                [&]() -> const ExperienceMap& { return r.runtime.experience_map(); }, [] { return false; }, ""},
               out.Outputs()),
      ConfigError);
}

}  // namespace
}  // namespace lslam::ros1
