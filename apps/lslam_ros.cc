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

int main(int argc, char** argv) {
  // ROS strips its remappings (name:=value) from argv; Ctrl-C is ours, as in lslam-run.
  ros::init(argc, argv, "lslam", ros::init_options::NoSigintHandler);
  CLI::App app{"The latentslam runtime as a ROS 1 node (private parameters: docs/ros.md).", "lslam-ros"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 1);
  return lslam::app::Main(app, argc, argv, flags, [&] {
    using namespace lslam;
    ::ros::NodeHandle nh, pnh("~");
    const ros1::NodeParameters p = ros1::ReadNodeParameters(pnh);
    std::vector<std::string> sets = flags.sets;
    sets.insert(sets.end(), p.overrides.begin(), p.overrides.end());
    if (!p.view_cells.empty()) sets.push_back("view_cells.kind=" + p.view_cells);
    infer::SetTorchThreads(flags.threads);
    // Commands come as a bare array: not checked by name.
    app::Mapper mapper(
        {p.config.empty() ? flags.config : p.config, sets, p.model, {}, "ROS topic " + p.image_topic, 0, p.load_map});
    if (flags.check) SaveSchedule::Parse(p.save_every);  // else the node parses it
    if (app::CheckOnly(flags, mapper.resolved())) return kExitOk;
    InstallStopHandlers();
    if (!p.out.empty()) mapper.StartOutputs(p.out);
    const auto& posterior = mapper.cells().posterior;

    auto markers = pnh.advertise<visualization_msgs::MarkerArray>("map_markers", 1, true);
    auto pose = pnh.advertise<geometry_msgs::PoseStamped>("pose", 10);
    auto view_cell = pnh.advertise<std_msgs::Int32>("view_cell", 10);
    auto latency = pnh.advertise<std_msgs::Float32>("latency_ms", 10);
    auto tf = nh.advertise<tf2_msgs::TFMessage>("/tf", 10);
    const ros1::NodeMapping mapping{[&](const Frame& f) { return mapper.Map(f); },
                                    [&]() -> const ExperienceMap& { return mapper.runtime().experience_map(); },
                                    [&] {
                                      if (!mapper.has_outputs()) return false;
                                      mapper.SaveMap();
                                      return true;
                                    },
                                    p.out + "/map.json"};
    const ros1::NodeOutputs outputs{[&](const auto& m) { pose.publish(m); }, [&](const auto& m) { tf.publish(m); },
                                    [&](const auto& m) { view_cell.publish(m); },
                                    [&](const auto& m) { latency.publish(m); },
                                    [&](const auto& m) { markers.publish(m); }};
    ros1::SlamNode node(p, posterior ? size_t(posterior->info().action_size) : 0, mapping, outputs);

    // The subscriptions on a queue and thread of their own, which only queue (ros1::FrameIntake);
    // the mapping and the save service stay on this thread.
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
    if (mapper.has_outputs()) {
      mapper.Finish({{"source", "ROS " + p.image_topic + " + " + p.odom_topic},
                     {"interrupted", StopRequested()},
                     {"sync", node.SyncSummary()}});
      spdlog::info("outputs in {}", p.out);
    }
    ::ros::shutdown();
    return kExitOk;
  });
}
