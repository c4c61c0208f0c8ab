// lslam-run: the onboard SLAM runtime. Latent (or pixel-template) view cells, pose cells and an
// experience map, built from a flight, a video, an image folder or a live camera.
#include <spdlog/spdlog.h>

#include "app.h"
#include "latentslam/infer/torch_threads.h"
#include "latentslam/io/flight.h"
#include "latentslam/io/map_output.h"
#include "latentslam/io/run_manifest.h"
#include "latentslam/slam/frame_loop.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/slam/slam_runtime.h"
#include "latentslam/source/capture_source.h"
#include "latentslam/source/flight_source.h"
#include "latentslam/source/image_folder_source.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/progress.h"
#include "latentslam/util/stop_signal.h"
#include "mapper.h"

namespace {

// lslam-run's own flags, as the command line gives them.
struct RunFlags {
  std::string model, flight, video, crop, images, odometry_csv, out, view_cells, load_map, save_every = "30s";
  std::string actions = "source", motion = "source";
  int camera = -1;
  long long max_frames = 0, first_frame = 0;
  double fps = 10;
  bool realtime = false, crop_given = false;
};

void AddRunFlags(CLI::App& app, RunFlags& f) {
  app.add_option("--model", f.model,
                 "exported posterior (TorchScript model.pt; default: the shipped "
                 "data/models/lab/model.pt)")
      ->check(CLI::ExistingFile);
  auto* src = app.add_option_group("source", "where the frames come from (one of)");
  src->add_option("--flight", f.flight, "flight file (HDF5, format v1)")->check(CLI::ExistingFile);
  src->add_option("--video", f.video, "video file (no odometry: visual odometry is used)")->check(CLI::ExistingFile);
  auto* images = src->add_option("--images", f.images, "folder of .png/.jpg frames")->check(CLI::ExistingDirectory);
  src->add_option("--camera", f.camera, "live camera (OpenCV device index)")->check(CLI::NonNegativeNumber);
  src->require_option(1);
  app.add_option("--crop", f.crop, "x,y,w,h: use this rectangle of each video or camera frame");
  app.add_option("--odometry", f.odometry_csv,
                 "odometry CSV for --images: columns x, y, yaw (absolute) or vx, vy, "
                 "vyaw (body-frame velocity), optional z, timestamp")
      ->check(CLI::ExistingFile);
  app.add_option("--fps", f.fps, "frame rate of --images when --odometry gives no timestamps")
      ->check(CLI::Range(0.01, 10000.0))
      ->needs(images)
      ->capture_default_str();
  app.add_option("--out", f.out,
                 "output folder: map.json, trajectory.csv, frames.jsonl, summary.json, map.png, "
                 "map.html");
  app.add_option("--view-cells", f.view_cells, "view-cell kind (overrides view_cells.kind)")
      ->check(CLI::IsMember({"latent", "template"}));
  app.add_flag("--realtime", f.realtime, "pace the source at its frame rate and count frames over budget");
  app.add_option("--max-frames", f.max_frames, "stop after this many frames (0: all)")
      ->check(CLI::Range(0LL, lslam::app::kMaxFrameNumber));
  app.add_option("--first-frame", f.first_frame, "skip the source's frames before this one")
      ->check(CLI::Range(0LL, lslam::app::kMaxFrameNumber));
  app.add_option("--load-map", f.load_map, "continue from a saved map.json (relocalising in it)")
      ->check(CLI::ExistingFile);
  app.add_option("--save-every", f.save_every,
                 "also save map.json while running, every N frames (100) or seconds "
                 "(30s), 0 never: a killed run loses at most that much")
      ->capture_default_str();
  app.add_option("--actions", f.actions,
                 "source: the model gets the source's commands (refused when their names "
                 "are not the model's); none: it gets zero commands instead, as for a video")
      ->check(CLI::IsMember({"source", "none"}))
      ->capture_default_str();
  app.add_option("--motion", f.motion,
                 "source: the source's odometry or velocities (visual odometry where it has "
                 "none); visual: visual odometry of the images, the source's odometry not used")
      ->check(CLI::IsMember({"source", "visual"}))
      ->capture_default_str();
}

// The source the flags name, without its commands (--actions none) or its motion (--motion
// visual) when asked.
std::unique_ptr<lslam::FrameSource> OpenSource(const RunFlags& f) {
  const std::optional<cv::Rect> crop = f.crop_given ? std::optional(lslam::ParseCrop(f.crop)) : std::nullopt;
  std::unique_ptr<lslam::FrameSource> source = !f.flight.empty()  ? lslam::OpenFlightSource(f.flight)
                                               : !f.video.empty() ? lslam::OpenVideoSource(f.video, crop)
                                               : !f.images.empty()
                                                   ? lslam::OpenImageFolderSource(f.images, f.odometry_csv, f.fps)
                                                   : lslam::OpenCameraSource(f.camera, crop);
  spdlog::info("source: {}", source->label());
  if (source->frame_count() > 0 && f.first_frame >= source->frame_count()) {  // would map nothing
    throw lslam::ConfigError("--first-frame " + std::to_string(f.first_frame) + ": past the end of " + source->label() +
                             " (" + std::to_string(source->frame_count()) + " frames)");
  }
  if (f.actions == "none" && !source->action_names().empty()) {
    spdlog::warn("--actions none: the model gets zero commands, not the source's ({})",
                 fmt::join(source->action_names(), ", "));
    source = lslam::WithoutCommands(std::move(source));
  }
  if (f.motion == "visual") source = lslam::WithoutMotion(std::move(source));
  return source;
}

// The run in a few lines: counts, frames without a view and why, latency, map error.
void LogSummary(const nlohmann::json& s, const lslam::SlamConfig& config) {
  // Frames with no view: the latent view cells' uncertainty limit refused them (0: off).
  const double limit =
      config.view_cells.kind == lslam::ViewCellKind::kLatent ? config.view_cells.latent.max_uncertainty : 0.0;
  const std::string no_view_why = limit > 0 ? fmt::format("uncertainty above the limit {}", limit)
                                  : config.view_cells.kind == lslam::ViewCellKind::kLatent
                                      ? "no uncertainty limit"
                                      : "template view cells: no uncertainty limit";
  spdlog::info("{} frames: {} view cells, {} experiences, {} links, {} loop closures; {} of {} frames had no view ({})",
               s["frames"].get<int>(), s["view_cells"].get<int>(), s["experiences"].get<int>(), s["links"].get<int>(),
               s["loop_closures"].get<int>(), s["frames_without_view"].get<int>(), s["frames"].get<int>(), no_view_why);
  for (const char* stage : {"view_cells", "pose_cells", "experience_map", "total"}) {
    const auto& l = s["latency_ms"][stage];
    if (!l.empty())
      spdlog::info("latency {:>14}: p50 {:.3f} ms, p95 {:.3f} ms, max {:.3f} ms", stage, l["p50"].get<double>(),
                   l["p95"].get<double>(), l["max"].get<double>());
  }
  if (s.contains("map_error_m")) {
    const std::string raw = s.contains("odometry_error_m") ? fmt::format(" (raw odometry: rms {:.2f} m)",
                                                                         s["odometry_error_m"]["rms"].get<double>())
                                                           : std::string();
    spdlog::info("map error after alignment: rms {:.2f} m, max {:.2f} m{}", s["map_error_m"]["rms"].get<double>(),
                 s["map_error_m"]["max"].get<double>(), raw);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Build a topological map from a flight, video or camera with learned view cells.", "lslam-run"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 1);  // onboard: one inference thread by default
  RunFlags f;
  AddRunFlags(app, f);

  return lslam::app::Main(app, argc, argv, flags, [&] {
    std::vector<std::string> sets = flags.sets;
    if (!f.view_cells.empty()) sets.push_back("view_cells.kind=" + f.view_cells);
    lslam::infer::SetTorchThreads(flags.threads);
    f.crop_given = app.get_option("--crop")->count() > 0;

    // Every input is opened and checked before anything is written.
    std::unique_ptr<lslam::FrameSource> source = OpenSource(f);
    // The flight's identity for summary.json: its tracks' checksum (io/run_manifest.h). The source
    // has checked the file already, so it is read again without the probe (tracks only).
    const nlohmann::json flight =
        f.flight.empty() ? nlohmann::json()
                         : lslam::FlightIdentity(
                               f.flight, lslam::FlightReader(f.flight, lslam::FlightReader::TrialRead::kSkip).tracks());
    // The frames the run may see (0: not known), for the progress line and the template budget.
    int64_t total = std::max<int64_t>(0, source->frame_count() - f.first_frame);
    if (f.max_frames > 0) total = total > 0 ? std::min<int64_t>(total, f.max_frames) : f.max_frames;
    lslam::app::Mapper mapper(
        {flags.config, sets, f.model, source->action_names(), source->label(), total, f.load_map});
    lslam::SaveSchedule save_schedule = lslam::SaveSchedule::Parse(f.save_every);
    if (lslam::app::CheckOnly(flags, mapper.resolved())) return lslam::kExitOk;
    if (f.out.empty()) throw lslam::ConfigError("--out: required (the folder for the map)");

    // From here Ctrl-C (or SIGTERM) stops after the current frame and writes every output.
    lslam::InstallStopHandlers();
    mapper.StartOutputs(f.out);
    lslam::ProgressLine progress("frames", total);
    int64_t done = 0;
    const lslam::FrameLoopStats stats = lslam::RunFrameLoop(
        *source, mapper.loop(), {f.first_frame, f.max_frames, f.realtime, &lslam::StopFlag()},
        [&](const lslam::Frame& frame, const lslam::FrameResult& r) {
          mapper.Record(frame, r);
          if (r.experience.loop_closure)
            spdlog::debug("frame {}: loop closure at experience {}", frame.index, r.experience.experience);
          progress.Update(++done);
          if (save_schedule.Due(done, lslam::SteadySeconds())) mapper.SaveMap();
        });
    progress.Finish();
    nlohmann::json extra = {{"source", source->label()}, {"interrupted", stats.stopped}};
    if (!f.flight.empty()) extra["flight"] = flight;  // what lslam-eval checks the run against
    if (stats.stopped)
      spdlog::warn("stopped by signal {} after {} frames: writing the outputs", lslam::StopSignal(), stats.frames);
    if (f.realtime) extra["realtime_overruns"] = stats.overruns;
    LogSummary(mapper.Finish(extra), mapper.config());
    if (f.realtime) spdlog::info("--realtime: {} frames over their {:.1f} ms budget", stats.overruns, stats.budget_ms);
    spdlog::info("outputs in {}", f.out);
    return lslam::kExitOk;
  });
}
