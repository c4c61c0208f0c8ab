// One mapping set-up for every front end (lslam-run, lslam-ros, the Python module): the run
// config with its overrides, the view cells (the model and its calibration, or templates), a map
// to continue from, the runtime and its frame loop, and the run's outputs. Constructing a Mapper
// checks every input and writes nothing (so `--check` can print the resolved config); outputs
// start with StartOutputs. Wiring only: the work is in the libraries.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "latentslam/io/map_output.h"
#include "latentslam/slam/frame_loop.h"
#include "latentslam/slam/map_snapshot.h"
#include "latentslam/slam/slam_runtime.h"
#include "view_cells_setup.h"

namespace lslam::app {

struct MapperOptions {
  std::string config;                     // run config file ("": the defaults)
  std::vector<std::string> sets;          // key=value overrides (--set, ROS private parameters)
  std::string model;                      // "": the shipped model (latent view cells)
  std::vector<std::string> action_names;  // the source's commands ([]: none, the model gets zeros)
  std::string source;                     // the source's label, for messages
  int64_t frames = 0;                     // frames the run may see (template budget; 0: unknown)
  std::string load_map;                   // continue from this map.json ("": a new map)
};

class Mapper {
 public:
  explicit Mapper(const MapperOptions& options);

  const nlohmann::json& resolved() const { return resolved_; }  // the resolved config (config.json)
  const SlamConfig& config() const { return config_; }
  // The latent cells' posterior (nullptr for templates) and its model file ("" for templates);
  // the view cells themselves belong to the runtime.
  const infer::PosteriorFilter* posterior() const { return cells_.posterior.get(); }
  const std::string& model() const { return cells_.model; }
  const SlamRuntime& runtime() const { return *runtime_; }
  FrameLoop& loop() { return *loop_; }

  // Writes the run's outputs into `dir` from here on (io/map_output.h).
  void StartOutputs(const std::string& dir);
  bool has_outputs() const { return output_.has_value(); }
  // Records a frame the loop mapped into the outputs (none without StartOutputs).
  void Record(const Frame& frame, const FrameResult& result);
  // The loop's step and Record together.
  FrameResult Map(const Frame& frame);
  // map.json into the outputs now (--save-every, the ROS save service).
  void SaveMap();
  // Writes every output and returns summary.json: `extra` with what every run says (view-cell
  // kind, model and posterior step, inference threads, the loaded map) added.
  nlohmann::json Finish(nlohmann::json extra);

 private:
  SlamConfig config_;
  ViewCellsSetup cells_;
  std::optional<MapSnapshot> saved_;
  std::string load_map_;
  nlohmann::json resolved_;
  std::optional<SlamRuntime> runtime_;
  std::optional<FrameLoop> loop_;
  std::optional<MapOutput> output_;
};

}  // namespace lslam::app
