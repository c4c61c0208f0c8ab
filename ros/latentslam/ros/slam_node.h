// lslam-ros's node without its ROS plumbing: the intake's decided frames mapped one by one, each
// published (pose in the map frame, the map -> odom transform, the view cell, the latency), the
// map's markers every ~markers_period seconds of stamps, the periodic save, the ~save_map
// service and the shutdown flush. What it maps with and where it publishes are callbacks, so a
// test drives it with real messages and no roscore; apps/lslam_ros.cc binds them to the mapper,
// the ROS publishers, subscriptions and the service (voxblox's tsdf_server_node shape).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Int32.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>
#include <nlohmann/json.hpp>

#include "latentslam/io/map_output.h"
#include "latentslam/ros/frame_intake.h"
#include "latentslam/ros/parameters.h"
#include "latentslam/slam/experience_map.h"
#include "latentslam/slam/slam_runtime.h"

namespace lslam::ros1 {

// Where the node publishes (lslam-ros: ROS publishers; a test: recorders). Each must be set.
struct NodeOutputs {
  std::function<void(const geometry_msgs::PoseStamped&)> pose;
  std::function<void(const tf2_msgs::TFMessage&)> tf;
  std::function<void(const std_msgs::Int32&)> view_cell;
  std::function<void(const std_msgs::Float32&)> latency_ms;
  std::function<void(const visualization_msgs::MarkerArray&)> markers;
};

// What the node maps with (lslam-ros: app::Mapper).
struct NodeMapping {
  std::function<FrameResult(const Frame&)> map;          // one frame (and its record)
  std::function<const ExperienceMap&()> experience_map;  // the map as it stands
  std::function<bool()> save_map;                        // map.json now; false: nowhere to save
  std::string saved_to;                                  // where save_map writes, for the service's reply
};

class SlamNode {
 public:
  // `command_size`: the values a command must have (0: any). Throws ConfigError on a bad
  // ~save_every.
  SlamNode(const NodeParameters& parameters, size_t command_size, NodeMapping mapping, NodeOutputs outputs);

  // The subscriptions' callbacks bind here (any thread).
  FrameIntake& intake() { return intake_; }
  // Subscribes the intake to the image, odometry and commands topics on `receiver` (its own
  // callback queue and thread), with queues that hold ~queue seconds at the expected rates.
  std::vector<::ros::Subscriber> Subscribe(::ros::NodeHandle& receiver);
  // Maps what the intake has decided, waiting up to `wait_s` when nothing is queued; returns the
  // frames mapped.
  size_t SpinOnce(double wait_s);
  // The streams ended: maps every waiting image with the odometry there is and publishes the
  // markers once more; returns the frames mapped.
  size_t Finish();
  // The ~save_map service.
  bool OnSaveMap(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);

  int64_t frames() const { return frames_; }
  // The intake's counts as summary.json's "sync" object, and as one log line.
  nlohmann::json SyncSummary() const;
  std::string StatsLine() const;

 private:
  size_t Map(std::vector<Frame> ready);
  void PublishMarkers(const ::ros::Time& stamp);

  const NodeParameters parameters_;
  NodeMapping mapping_;
  NodeOutputs outputs_;
  FrameIntake intake_;
  SaveSchedule save_schedule_;
  int64_t frames_ = 0;
  double last_markers_ = -1e300;
};

}  // namespace lslam::ros1
