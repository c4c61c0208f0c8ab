#include "slam_session.h"

#include "view_cells_setup.h"
#include "latentslam/io/map_file.h"
#include "latentslam/io/map_output.h"
#include "latentslam/slam/frame_loop.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/util/errors.h"

namespace lslam::python {

struct Session::Impl {
  app::ViewCellsSetup cells;
  nlohmann::json parameters;
  std::optional<SlamRuntime> runtime;
  std::optional<FrameLoop> loop;
  std::optional<MapOutput> output;
  int64_t frames = 0;
  bool finished = false;
};

Session::Session(const SessionOptions& o) : impl_(std::make_unique<Impl>()) {
  // lslam-run's set-up, in its order: the model's calibration fills the view-cell keys the
  // config leaves out before the config is resolved.
  const auto doc = config::LoadDocument(o.config, o.sets);
  auto config = config::Parse<SlamConfig>(doc);
  impl_->cells = app::MakeViewCells(config, doc, o.model, o.action_names, "the frames given to step()", o.frames);
  const PoseCellGrid grid{config.pose_cells.dim_xy, config.pose_cells.dim_th};
  const auto saved = o.load_map.empty() ? std::optional<MapSnapshot>() : ReadMapFile(o.load_map, &grid);
  impl_->parameters = config::ToJson(config);
  impl_->runtime.emplace(config, std::move(impl_->cells.cells));
  if (saved) impl_->runtime->Restore(*saved);
  impl_->loop.emplace(*impl_->runtime, config.visual_odometry);
  if (!o.out.empty()) impl_->output.emplace(o.out, impl_->parameters);
}

Session::~Session() = default;

FrameResult Session::Step(const SessionFrame& in) {
  if (impl_->finished) throw ConfigError("step(): the session has finished (its outputs are written)");
  if (!in.action.empty() && action_size() > 0 && int(in.action.size()) != action_size()) {
    throw ConfigError("action: " + std::to_string(in.action.size()) + " values, the model takes " +
                      std::to_string(action_size()));
  }
  Frame f;
  f.index = impl_->frames;
  f.timestamp = in.timestamp;
  f.rgb = in.rgb;  // a header over the caller's pixels, not a copy
  f.odometry = in.odometry;
  f.velocity = in.velocity;
  f.action = in.action;
  f.groundtruth = in.groundtruth;
  const FrameResult r = impl_->loop->Process(f);
  if (impl_->output) {
    FrameRecord record{f.index, f.timestamp, f.odometry, std::nullopt, f.rgb};
    if (f.groundtruth && f.groundtruth->size() >= 4) record.groundtruth = f.groundtruth->head<4>();
    impl_->output->Add(record, r);
  }
  ++impl_->frames;
  return r;
}

int64_t Session::frames() const { return impl_->frames; }
const SlamRuntime& Session::runtime() const { return *impl_->runtime; }
const nlohmann::json& Session::parameters() const { return impl_->parameters; }
std::string Session::model() const { return impl_->cells.model; }
int Session::action_size() const { return impl_->cells.posterior ? impl_->cells.posterior->info().action_size : 0; }

void Session::SaveMap(const std::string& path) const {
  WriteMapFile(path, impl_->runtime->Snapshot(), impl_->parameters);
}

nlohmann::json Session::Finish() {
  if (!impl_->output) throw ConfigError("finish(): the session has no out folder (Slam(out=...))");
  if (impl_->finished) throw ConfigError("finish(): the outputs are written already");
  nlohmann::json extra = {{"source", "Python latentslam.Slam"},
                          {"view_cells_kind", impl_->parameters["view_cells"]["kind"]},
                          {"interrupted", false}};
  if (impl_->cells.posterior) {
    extra["model"] = impl_->cells.model;
    extra["posterior_step"] = impl_->cells.posterior->info().backend;
  }
  impl_->finished = true;
  return impl_->output->Finish(*impl_->runtime, extra);
}

}  // namespace lslam::python
