// lslam-ros: the onboard runtime as a ROS 1 node (docs/ros.md). Wiring only: the library under
// lslam-run (view cells, frame loop, runtime, outputs) fed by a camera and an odometry topic,
// received on a thread of their own and paired by stamp (ros/frame_intake.h); it publishes the
// experience map as rviz markers, the pose in the map frame with the map -> odom transform, the
// active view cell and the per-frame latency.
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <spdlog/spdlog.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Float32MultiArray.h>
#include <std_msgs/Int32.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>

#include "app.h"
#include "latentslam/infer/torch_threads.h"
#include "latentslam/io/map_output.h"
#include "latentslam/ros/frame_intake.h"
#include "latentslam/ros/parameters.h"
#include "latentslam/ros/slam_node.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/stop_signal.h"
#include "mapper.h"

namespace {
using namespace lslam;

// lslam-run's set-up (app::Mapper) from the node's parameters over the command line's config and
// --set.
app::MapperOptions MapperOptionsOf(const app::CommonFlags& flags, const ros1::NodeParameters& p) {
  std::vector<std::string> sets = flags.sets;
  sets.insert(sets.end(), p.overrides.begin(), p.overrides.end());
  if (!p.view_cells.empty()) sets.push_back("view_cells.kind=" + p.view_cells);
  // Commands come as a bare array: not checked by name.
  return {p.config.empty() ? flags.config : p.config, sets, p.model, {}, "ROS topic " + p.image_topic, 0, p.load_map};
}

// The node's topics (docs/ros.md), advertised for as long as it runs.
struct Publishers {
  Publishers(::ros::NodeHandle& nh, ::ros::NodeHandle& pnh)
      : markers(pnh.advertise<visualization_msgs::MarkerArray>("map_markers", 1, true)),
        pose(pnh.advertise<geometry_msgs::PoseStamped>("pose", 10)),
        view_cell(pnh.advertise<std_msgs::Int32>("view_cell", 10)),
        latency(pnh.advertise<std_msgs::Float32>("latency_ms", 10)),
        tf(nh.advertise<tf2_msgs::TFMessage>("/tf", 10)) {}

  ros1::NodeOutputs Outputs() {
    return {[this](const auto& m) { pose.publish(m); }, [this](const auto& m) { tf.publish(m); },
            [this](const auto& m) { view_cell.publish(m); }, [this](const auto& m) { latency.publish(m); },
            [this](const auto& m) { markers.publish(m); }};
  }

  ::ros::Publisher markers, pose, view_cell, latency, tf;
};

ros1::NodeMapping MappingOf(app::Mapper& mapper, const std::string& out) {
  return {[&mapper](const Frame& f) { return mapper.Map(f); },
          [&mapper]() -> const ExperienceMap& { return mapper.runtime().experience_map(); },
          [&mapper] {
            if (!mapper.has_outputs()) return false;
            mapper.SaveMap();
            return true;
          },
          out + "/map.json"};
}

// Until Ctrl-C or ROS shuts down: the subscriptions on a queue and thread of their own, which
// only queue (ros1::FrameIntake); the mapping and the save service on this thread.
void Spin(ros1::SlamNode& node, ::ros::NodeHandle& pnh, const ros1::NodeParameters& p) {
  ::ros::CallbackQueue receive_queue;
  ::ros::NodeHandle receiver;
  receiver.setCallbackQueue(&receive_queue);
  const auto subscribers = node.Subscribe(receiver);
  auto save = pnh.advertiseService("save_map", &ros1::SlamNode::OnSaveMap, &node);
  spdlog::info("listening: images on {}{}, odometry on {}; publishing {}/map_markers, {}/pose", p.image_topic,
               p.compressed ? " (compressed)" : "", p.odom_topic, pnh.getNamespace(), pnh.getNamespace());
  ::ros::AsyncSpinner spinner(1, &receive_queue);
  spinner.start();
  while (::ros::ok() && !StopRequested()) {
    ::ros::getGlobalCallbackQueue()->callAvailable();
    node.SpinOnce(0.05);
  }
  spinner.stop();
  node.Finish();
  spdlog::info("{}", node.StatsLine());
}

// The outputs (when ~out is set) with the node's sources and its stamp pairing in summary.json.
void FinishOutputs(app::Mapper& mapper, const ros1::SlamNode& node, const ros1::NodeParameters& p) {
  if (!mapper.has_outputs()) return;
  mapper.Finish({{"source", "ROS " + p.image_topic + " + " + p.odom_topic},
                 {"interrupted", StopRequested()},
                 {"sync", node.SyncSummary()}});
  spdlog::info("outputs in {}", p.out);
}

}  // namespace

int main(int argc, char** argv) {
  // ROS strips its remappings (name:=value) from argv; Ctrl-C is ours, as in lslam-run.
  ::ros::init(argc, argv, "lslam", ::ros::init_options::NoSigintHandler);
  CLI::App app{"The latentslam runtime as a ROS 1 node (private parameters: docs/ros.md).", "lslam-ros"};
  app::CommonFlags flags;
  app::AddCommonFlags(app, flags, 1);
  return app::Main(app, argc, argv, flags, [&] {
    ::ros::NodeHandle nh, pnh("~");
    const ros1::NodeParameters p = ros1::ReadNodeParameters(pnh);
    infer::SetTorchThreads(flags.threads);
    app::Mapper mapper(MapperOptionsOf(flags, p));
    if (flags.check) SaveSchedule::Parse(p.save_every);  // else the node parses it
    if (app::CheckOnly(flags, mapper.resolved())) return kExitOk;
    InstallStopHandlers();
    if (!p.out.empty()) mapper.StartOutputs(p.out);
    const infer::PosteriorFilter* posterior = mapper.posterior();
    Publishers publishers(nh, pnh);
    ros1::SlamNode node(p, posterior ? size_t(posterior->info().action_size) : 0, MappingOf(mapper, p.out),
                        publishers.Outputs());
    Spin(node, pnh, p);
    FinishOutputs(mapper, node, p);
    ::ros::shutdown();
    return kExitOk;
  });
}
