// lslam-run: the onboard SLAM runtime. Latent (or pixel-template) view cells, pose cells and an
// experience map, built from a flight, a video, an image folder or a live camera.
#include <spdlog/spdlog.h>

#include "app.h"
#include "mapper.h"
#include "latentslam/util/errors.h"
#include "latentslam/io/capture_source.h"
#include "latentslam/io/flight.h"
#include "latentslam/io/flight_source.h"
#include "latentslam/io/image_folder_source.h"
#include "latentslam/infer/torch_threads.h"
#include "latentslam/io/map_output.h"
#include "latentslam/io/run_manifest.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/slam/frame_loop.h"
#include "latentslam/slam/slam_runtime.h"
#include "latentslam/util/progress.h"
#include "latentslam/util/stop_signal.h"

int main(int argc, char** argv) {
  CLI::App app{"Build a topological map from a flight, video or camera with learned view cells.",
               "lslam-run"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 1);  // onboard: one inference thread by default
  std::string model, flight_path, video, crop, images, odometry_csv, out, view_cells, load_map, save_every = "30s";
  int camera = -1;
  long long max_frames = 0, first_frame = 0;
  bool realtime = false;
  app.add_option("--model", model, "exported posterior (TorchScript model.pt; default: the shipped "
                 "data/models/lab/model.pt)")->check(CLI::ExistingFile);
  auto* src = app.add_option_group("source", "where the frames come from (one of)");
  src->add_option("--flight", flight_path, "flight file (HDF5, format v1)")->check(CLI::ExistingFile);
  src->add_option("--video", video, "video file (no odometry: visual odometry is used)")->check(CLI::ExistingFile);
  auto* images_opt = src->add_option("--images", images, "folder of .png/.jpg frames")->check(CLI::ExistingDirectory);
  src->add_option("--camera", camera, "live camera (OpenCV device index)")->check(CLI::NonNegativeNumber);
  src->require_option(1);
  auto* crop_opt = app.add_option("--crop", crop, "x,y,w,h: use this rectangle of each video or camera frame");
  app.add_option("--odometry", odometry_csv, "odometry CSV for --images: columns x, y, yaw (absolute) or vx, vy, vyaw "
                 "(body-frame velocity), optional z, timestamp")
      ->check(CLI::ExistingFile);
  double fps = 10;
  app.add_option("--fps", fps, "frame rate of --images when --odometry gives no timestamps")
      ->check(CLI::Range(0.01, 10000.0))
      ->needs(images_opt)
      ->capture_default_str();
  app.add_option("--out", out, "output folder: map.json, trajectory.csv, frames.jsonl, summary.json, map.png");
  app.add_option("--view-cells", view_cells, "view-cell kind (overrides view_cells.kind)")
      ->check(CLI::IsMember({"latent", "template"}));
  app.add_flag("--realtime", realtime, "pace the source at its frame rate and count frames over budget");
  app.add_option("--max-frames", max_frames, "stop after this many frames (0: all)")
      ->check(CLI::Range(0LL, lslam::app::kMaxFrameNumber));
  app.add_option("--first-frame", first_frame, "skip the source's frames before this one")
      ->check(CLI::Range(0LL, lslam::app::kMaxFrameNumber));
  app.add_option("--load-map", load_map, "continue from a saved map.json (relocalising in it)")->check(CLI::ExistingFile);
  app.add_option("--save-every", save_every, "also save map.json while running, every N frames (100) or seconds "
                 "(30s), 0 never: a killed run loses at most that much")
      ->capture_default_str();
  std::string actions = "source";
  app.add_option("--actions", actions, "source: the model gets the source's commands (refused when their names are "
                 "not the model's); none: it gets zero commands instead, as for a video")
      ->check(CLI::IsMember({"source", "none"}))
      ->capture_default_str();
  std::string motion = "source";
  app.add_option("--motion", motion, "source: the source's odometry or velocities (visual odometry where it has "
                 "none); visual: visual odometry of the images, the source's odometry not used")
      ->check(CLI::IsMember({"source", "visual"}))
      ->capture_default_str();

  return lslam::app::Main(app, argc, argv, flags, [&] {
    std::vector<std::string> sets = flags.sets;
    if (!view_cells.empty()) sets.push_back("view_cells.kind=" + view_cells);
    lslam::infer::SetTorchThreads(flags.threads);

    // Every input is opened and checked before anything is written.
    const std::optional<cv::Rect> crop_rect = crop_opt->count() == 0 ? std::nullopt : std::optional(lslam::ParseCrop(crop));
    std::unique_ptr<lslam::FrameSource> source =
        !flight_path.empty() ? lslam::OpenFlightSource(flight_path)
        : !video.empty()     ? lslam::OpenVideoSource(video, crop_rect)
        : !images.empty()    ? lslam::OpenImageFolderSource(images, odometry_csv, fps)
                             : lslam::OpenCameraSource(camera, crop_rect);
    spdlog::info("source: {}", source->label());
    if (source->frame_count() > 0 && first_frame >= source->frame_count()) {  // would map nothing
      throw lslam::ConfigError("--first-frame " + std::to_string(first_frame) + ": past the end of " + source->label() +
                               " (" + std::to_string(source->frame_count()) + " frames)");
    }
    if (actions == "none" && !source->action_names().empty()) {
      spdlog::warn("--actions none: the model gets zero commands, not the source's ({})",
                   fmt::join(source->action_names(), ", "));
      source = lslam::WithoutCommands(std::move(source));
    }
    if (motion == "visual") source = lslam::WithoutMotion(std::move(source));
    // The flight's identity for summary.json: its tracks' checksum (io/run_manifest.h). The source
    // has checked the file already, so it is read again without the probe (tracks only).
    const nlohmann::json flight = flight_path.empty() ? nlohmann::json() : lslam::FlightIdentity(flight_path,
        lslam::FlightReader(flight_path, lslam::FlightReader::Probe::kNo).tracks());
    // The frames the run may see (0: not known), for the progress line and the template budget.
    int64_t total = std::max<int64_t>(0, source->frame_count() - first_frame);
    if (max_frames > 0) total = total > 0 ? std::min<int64_t>(total, max_frames) : max_frames;
    lslam::app::Mapper mapper({flags.config, sets, model, source->action_names(), source->label(), total, load_map});
    lslam::SaveSchedule save_schedule = lslam::SaveSchedule::Parse(save_every);
    if (flags.check) {
      lslam::app::PrintConfig(mapper.resolved().dump(2));
      return lslam::kExitOk;
    }
    if (out.empty()) throw lslam::ConfigError("--out: required (the folder for the map)");

    // From here Ctrl-C (or SIGTERM) stops after the current frame and writes every output.
    lslam::InstallStopHandlers();
    mapper.StartOutputs(out);
    lslam::ProgressLine progress("frames", total);
    int64_t done = 0;
    const lslam::FrameLoopStats stats = lslam::RunFrameLoop(
        *source, mapper.loop(), {first_frame, max_frames, realtime, &lslam::StopFlag()},
        [&](const lslam::Frame& frame, const lslam::FrameResult& r) {
          mapper.Record(frame, r);
          if (r.experience.loop_closure) spdlog::debug("frame {}: loop closure at experience {}", frame.index, r.experience.experience);
          progress.Update(++done);
          if (save_schedule.Due(done, lslam::SteadySeconds())) mapper.SaveMap();
        });
    progress.Finish();
    nlohmann::json extra = {{"source", source->label()}, {"interrupted", stats.stopped}};
    if (!flight_path.empty()) extra["flight"] = flight;   // what lslam-eval checks the run against
    if (stats.stopped) spdlog::warn("stopped by signal {} after {} frames: writing the outputs", lslam::StopSignal(), stats.frames);
    if (realtime) extra["realtime_overruns"] = stats.overruns;
    const auto s = mapper.Finish(extra);
    const lslam::SlamConfig& config = mapper.config();
    // Frames with no view: the latent view cells' uncertainty limit refused them (0: off).
    const double limit = config.view_cells.kind == "latent" ? config.view_cells.latent.max_uncertainty : 0.0;
    const std::string no_view_why =
        limit > 0 ? fmt::format("uncertainty above the limit {}", limit)
                  : config.view_cells.kind == "latent" ? "no uncertainty limit" : "template view cells: no uncertainty limit";
    spdlog::info("{} frames: {} view cells, {} experiences, {} links, {} loop closures; {} of {} frames had no view ({})",
                 s["frames"].get<int>(), s["view_cells"].get<int>(), s["experiences"].get<int>(), s["links"].get<int>(),
                 s["loop_closures"].get<int>(), s["frames_without_view"].get<int>(), s["frames"].get<int>(), no_view_why);
    for (const char* stage : {"view_cells", "pose_cells", "experience_map", "total"}) {
      const auto& l = s["latency_ms"][stage];
      if (!l.empty()) spdlog::info("latency {:>14}: p50 {:.3f} ms, p95 {:.3f} ms, max {:.3f} ms", stage,
                                   l["p50"].get<double>(), l["p95"].get<double>(), l["max"].get<double>());
    }
    if (s.contains("map_error_m")) {
      const std::string raw = s.contains("odometry_error_m")
                                  ? fmt::format(" (raw odometry: rms {:.2f} m)", s["odometry_error_m"]["rms"].get<double>())
                                  : std::string();
      spdlog::info("map error after alignment: rms {:.2f} m, max {:.2f} m{}", s["map_error_m"]["rms"].get<double>(),
                   s["map_error_m"]["max"].get<double>(), raw);
    }
    if (realtime) spdlog::info("--realtime: {} frames over their {:.1f} ms budget", stats.overruns, stats.budget_ms);
    spdlog::info("outputs in {}", out);
    return lslam::kExitOk;
  });
}
