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
#include "mapper.h"
#include "latentslam/infer/torch_threads.h"
#include "latentslam/io/map_output.h"
#include "latentslam/ros/conversions.h"
#include "latentslam/ros/frame_intake.h"
#include "latentslam/ros/map_markers.h"
#include "latentslam/ros/parameters.h"
#include "latentslam/slam/frame_loop.h"
#include "latentslam/slam/slam_runtime.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/progress.h"
#include "latentslam/util/stop_signal.h"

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
    app::Mapper mapper({p.config.empty() ? flags.config : p.config, sets, p.model, {}, "ROS topic " + p.image_topic, 0,
                        p.load_map});
    SaveSchedule save_schedule = SaveSchedule::Parse(p.save_every);
    if (flags.check) {
      app::PrintConfig(mapper.resolved().dump(2));
      return kExitOk;
    }
    InstallStopHandlers();
    if (!p.out.empty()) mapper.StartOutputs(p.out);
    const app::ViewCellsSetup& cells = mapper.cells();
    const SlamRuntime& runtime = mapper.runtime();
    ros1::FrameIntake intake({p.queue_s, p.sync_tolerance_s,
                              cells.posterior ? size_t(cells.posterior->info().action_size) : 0, p.image_topic,
                              p.commands_topic});

    auto markers = pnh.advertise<visualization_msgs::MarkerArray>("map_markers", 1, true);
    auto pose = pnh.advertise<geometry_msgs::PoseStamped>("pose", 10);
    auto view_cell = pnh.advertise<std_msgs::Int32>("view_cell", 10);
    auto latency = pnh.advertise<std_msgs::Float32>("latency_ms", 10);
    auto tf = nh.advertise<tf2_msgs::TFMessage>("/tf", 10);
    int64_t frames = 0;
    double last_markers = -1e300;
    const auto publish_markers = [&](const ::ros::Time& stamp) {
      markers.publish(ros1::MapMarkers(runtime.experience_map(), p.map_frame, stamp));
    };
    const auto map = [&](std::vector<Frame> ready) {
      for (Frame& f : ready) {
        f.index = frames++;
        const FrameResult r = mapper.Map(f);
        if (mapper.has_outputs() && save_schedule.Due(frames, SteadySeconds())) mapper.SaveMap();
        std_msgs::Header h;
        h.stamp.fromSec(f.timestamp);
        h.frame_id = p.map_frame;
        pose.publish(ros1::MapPose(r.map_pose, (*f.odometry)[2], h));
        tf2_msgs::TFMessage t;
        t.transforms.push_back(ros1::MapToOdom(r.map_pose, *f.odometry, h, p.odom_frame));
        tf.publish(t);
        std_msgs::Int32 cell;
        cell.data = r.view.cell;
        view_cell.publish(cell);
        std_msgs::Float32 ms;
        ms.data = float(r.ms_total);
        latency.publish(ms);
        if (f.timestamp - last_markers >= p.markers_period_s) {
          publish_markers(h.stamp);
          last_markers = f.timestamp;
        }
      }
    };
    // The subscriptions on a queue and thread of their own, which only queue (ros1::FrameIntake);
    // the mapping and the save service stay on this thread.
    ::ros::CallbackQueue receive_queue;
    ::ros::NodeHandle receiver;
    receiver.setCallbackQueue(&receive_queue);
    const uint32_t image_queue = ros1::FrameIntake::QueueLength(p.queue_s, p.image_rate_hz);
    ::ros::Subscriber image =
        p.compressed ? receiver.subscribe(p.image_topic, image_queue, &ros1::FrameIntake::OnCompressedImage, &intake)
                     : receiver.subscribe(p.image_topic, image_queue, &ros1::FrameIntake::OnImage, &intake);
    auto odometry = receiver.subscribe(p.odom_topic, ros1::FrameIntake::QueueLength(p.queue_s, p.odom_rate_hz),
                                       &ros1::FrameIntake::OnOdometry, &intake);
    ::ros::Subscriber commands;
    if (!p.commands_topic.empty()) commands = receiver.subscribe(p.commands_topic, 10, &ros1::FrameIntake::OnCommand, &intake);
    auto save = pnh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        "save_map", [&](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          if (!mapper.has_outputs()) {
            res.message = "no ~out folder to save into";
            return true;
          }
          mapper.SaveMap();
          publish_markers(::ros::Time::now());
          res.success = true;
          res.message = p.out + "/map.json: " + std::to_string(runtime.experience_map().experiences().size()) + " experiences";
          return true;
        });
    spdlog::info("listening: images on {}{}, odometry on {}; publishing {}/map_markers, {}/pose", p.image_topic,
                 p.compressed ? " (compressed)" : "", p.odom_topic, pnh.getNamespace(), pnh.getNamespace());
    ::ros::AsyncSpinner spinner(1, &receive_queue);
    spinner.start();
    while (::ros::ok() && !StopRequested()) {
      ::ros::getGlobalCallbackQueue()->callAvailable();
      map(intake.Take(0.05));
    }
    spinner.stop();
    map(intake.Flush());
    publish_markers(::ros::Time::now());
    const ros1::FrameIntakeStats s = intake.stats();
    spdlog::info("{} frames mapped; {} images, {} missed upstream, {} dropped behind, {} stale, {} without odometry "
                 "within {} s, {} undecodable; {} odometry missed upstream, {} stale",
                 frames, s.sync.images, s.missed, s.dropped_behind, s.sync.stale_images, s.sync.unpaired,
                 p.sync_tolerance_s, s.undecodable, s.missed_odometry, s.sync.stale_odometry);
    if (mapper.has_outputs()) {
      const nlohmann::json extra = {
          {"source", "ROS " + p.image_topic + " + " + p.odom_topic},
          {"interrupted", StopRequested()},
          {"sync", {{"images", s.sync.images}, {"missed_images", s.missed}, {"dropped_behind", s.dropped_behind},
                    {"stale_images", s.sync.stale_images}, {"unpaired_images", s.sync.unpaired},
                    {"undecodable_images", s.undecodable}, {"missed_odometry", s.missed_odometry},
                    {"stale_odometry", s.sync.stale_odometry},
                    {"dropped_commands", s.dropped_commands}}}};
      mapper.Finish(extra);
      spdlog::info("outputs in {}", p.out);
    }
    ::ros::shutdown();
    return kExitOk;
  });
}
