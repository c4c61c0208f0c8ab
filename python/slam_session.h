// The runtime as a library object, for the Python module (python/module.cc): what lslam-run sets
// up (config, view cells, a loaded map, the outputs) and its frame loop, one frame per call, so
// that a caller feeding a flight's frames in order gets the outputs lslam-run writes for that
// flight, map.json byte for byte. No pybind11 here: the module only converts arrays and errors.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "latentslam/slam/slam_runtime.h"

namespace lslam::python {

struct SessionOptions {
  std::string model;                      // "" : the shipped model (latent view cells)
  std::string config;                     // a run config file, "" for the defaults
  std::vector<std::string> sets;          // key=value overrides, as lslam-run --set
  std::vector<std::string> action_names;  // the commands step() will get ([]: none, zeros)
  std::string load_map;                   // continue from this map.json
  std::string out;                        // write lslam-run's outputs here on Finish ("": none)
  int64_t frames = 0;                     // frames expected (template budget check; 0: unknown)
};

// One frame's inputs; `rgb` is CV_8UC3 in RGB order and is only read during Step.
struct SessionFrame {
  cv::Mat rgb;
  double timestamp = 0;
  std::optional<Eigen::Vector4f> odometry;     // absolute x, y, z, yaw
  std::optional<Eigen::Vector3f> velocity;     // or forward, left, yaw rate
  std::vector<float> action;
  std::optional<Eigen::VectorXf> groundtruth;  // x, y, z, yaw, ...
};

class Session {
 public:
  // Throws ConfigError / DataError with lslam-run's messages.
  explicit Session(const SessionOptions& options);
  ~Session();

  FrameResult Step(const SessionFrame& frame);
  int64_t frames() const;
  const SlamRuntime& runtime() const;
  const nlohmann::json& parameters() const;  // the resolved config, as config.json holds it
  std::string model() const;                  // "" for template view cells
  int action_size() const;                    // the commands the model takes (0: templates)
  // map.json at `path`, as lslam-run --save-every writes it.
  void SaveMap(const std::string& path) const;
  // Writes every output into options.out as lslam-run does and returns summary.json; a
  // ConfigError when there is no `out`. Later steps are refused.
  nlohmann::json Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lslam::python
