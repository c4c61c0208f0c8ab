#include "latentslam/ros/slam_node.h"

#include <spdlog/fmt/fmt.h>

#include "latentslam/ros/conversions.h"
#include "latentslam/ros/map_markers.h"
#include "latentslam/util/progress.h"

namespace lslam::ros1 {

SlamNode::SlamNode(const NodeParameters& p, size_t command_size, NodeMapping mapping, NodeOutputs outputs)
    : parameters_(p),
      mapping_(std::move(mapping)),
      outputs_(std::move(outputs)),
      intake_({p.queue_s, p.sync_tolerance_s, command_size, p.image_topic, p.commands_topic}),
      save_schedule_(SaveSchedule::Parse(p.save_every)) {}

std::vector<::ros::Subscriber> SlamNode::Subscribe(::ros::NodeHandle& receiver) {
  const NodeParameters& p = parameters_;
  const uint32_t images = FrameIntake::QueueLength(p.queue_s, p.image_rate_hz);
  std::vector<::ros::Subscriber> subscribers = {
      p.compressed ? receiver.subscribe(p.image_topic, images, &FrameIntake::OnCompressedImage, &intake_)
                   : receiver.subscribe(p.image_topic, images, &FrameIntake::OnImage, &intake_),
      receiver.subscribe(p.odom_topic, FrameIntake::QueueLength(p.queue_s, p.odom_rate_hz), &FrameIntake::OnOdometry,
                         &intake_)};
  if (!p.commands_topic.empty()) {
    subscribers.push_back(receiver.subscribe(p.commands_topic, 10, &FrameIntake::OnCommand, &intake_));
  }
  return subscribers;
}

size_t SlamNode::Map(std::vector<Frame> ready) {
  for (Frame& f : ready) {
    f.index = frames_++;
    const FrameResult r = mapping_.map(f);
    if (save_schedule_.Due(frames_, SteadySeconds())) mapping_.save_map();
    std_msgs::Header h;
    h.stamp.fromSec(f.timestamp);
    h.frame_id = parameters_.map_frame;
    outputs_.pose(MapPose(r.map_pose, (*f.odometry)[2], h));
    tf2_msgs::TFMessage t;
    t.transforms.push_back(MapToOdom(r.map_pose, *f.odometry, h, parameters_.odom_frame));
    outputs_.tf(t);
    std_msgs::Int32 cell;
    cell.data = r.view.cell;
    outputs_.view_cell(cell);
    std_msgs::Float32 ms;
    ms.data = float(r.ms_total);
    outputs_.latency_ms(ms);
    if (f.timestamp - last_markers_ >= parameters_.markers_period_s) {
      PublishMarkers(h.stamp);
      last_markers_ = f.timestamp;
    }
  }
  return ready.size();
}

void SlamNode::PublishMarkers(const ::ros::Time& stamp) {
  outputs_.markers(MapMarkers(mapping_.experience_map(), parameters_.map_frame, stamp));
}

size_t SlamNode::SpinOnce(double wait_s) { return Map(intake_.Take(wait_s)); }

size_t SlamNode::Finish() {
  const size_t n = Map(intake_.Flush());
  PublishMarkers(::ros::Time::now());
  return n;
}

bool SlamNode::OnSaveMap(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (!mapping_.save_map()) {
    res.success = false;
    res.message = "no ~out folder to save into";
    return true;
  }
  PublishMarkers(::ros::Time::now());
  res.success = true;
  res.message =
      mapping_.saved_to + ": " + std::to_string(mapping_.experience_map().experiences().size()) + " experiences";
  return true;
}

nlohmann::json SlamNode::SyncSummary() const {
  const FrameIntakeStats s = intake_.stats();
  return {{"images", s.sync.images},
          {"missed_images", s.missed},
          {"dropped_behind", s.dropped_behind},
          {"stale_images", s.sync.stale_images},
          {"unpaired_images", s.sync.unpaired},
          {"undecodable_images", s.undecodable},
          {"missed_odometry", s.missed_odometry},
          {"stale_odometry", s.sync.stale_odometry},
          {"dropped_commands", s.dropped_commands}};
}

std::string SlamNode::StatsLine() const {
  const FrameIntakeStats s = intake_.stats();
  return fmt::format(
      "{} frames mapped; {} images, {} missed upstream, {} dropped behind, {} stale, {} without "
      "odometry within {} s, {} undecodable; {} odometry missed upstream, {} stale",
      frames_, s.sync.images, s.missed, s.dropped_behind, s.sync.stale_images, s.sync.unpaired,
      parameters_.sync_tolerance_s, s.undecodable, s.missed_odometry, s.sync.stale_odometry);
}

}  // namespace lslam::ros1
