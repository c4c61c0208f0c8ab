// The node's ROS parameters (lslam-ros, docs/ros.md): its own private parameters (topics, frames,
// files), and every other private parameter as an override of the JSON config, so that
// `_experience_map/closure_gate_m:=2.0` on the command line or in a launch file sets
// `experience_map.closure_gate_m` exactly as lslam-run's `--set` does.
#pragma once

#include <string>
#include <vector>

#include <ros/node_handle.h>

namespace lslam::ros1 {

struct NodeParameters {
  std::string config;              // ~config: JSON config file ("" for the defaults)
  std::string model;               // ~model: TorchScript posterior ("" for the shipped one)
  std::string view_cells;          // ~view_cells: latent or template ("" for the config's)
  std::string out;                 // ~out: folder for the outputs written at shutdown ("" none)
  std::string load_map;            // ~load_map: continue from this map.json
  std::string save_every = "30s";  // ~save_every: also save map.json while running, as lslam-run
  std::string image_topic = "camera/image_raw";
  bool compressed = false;  // ~compressed: image_topic carries sensor_msgs/CompressedImage
  std::string odom_topic = "/mavros/local_position/odom";
  std::string commands_topic;  // ~commands_topic: std_msgs/Float32MultiArray ("" none)
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  double sync_tolerance_s = 0.05;      // the farthest odometry a frame is paired with
  double queue_s = 2.0;                // ~queue: seconds of images held while the mapper is busy
  double image_rate_hz = 60;           // ~image_rate, ~odom_rate: the highest rates expected, which
  double odom_rate_hz = 500;           //   size the subscriber queues to hold ~queue seconds
  double markers_period_s = 1.0;       // how often the map markers are published
  std::vector<std::string> overrides;  // "key.path=value" from the other private parameters
};

// Reads `private_node`'s parameters. Throws ConfigError naming the parameter when one has the
// wrong type.
NodeParameters ReadNodeParameters(const ::ros::NodeHandle& private_node);

}  // namespace lslam::ros1
