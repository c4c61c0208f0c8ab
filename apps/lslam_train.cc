// lslam-train: learns the generative model (prior, posterior, likelihood) from flights and
// exports the posterior as TorchScript.
#include <spdlog/spdlog.h>

#include <thread>

#include "app.h"
#include "latentslam/infer/posterior_filter.h"
#include "latentslam/infer/torch_threads.h"
#include "latentslam/io/flight.h"
#include "latentslam/train/calibration.h"
#include "latentslam/train/distributed.h"
#include "latentslam/train/export.h"
#include "latentslam/train/train_config.h"
#include "latentslam/train/trainer.h"
#include "latentslam/util/errors.h"

namespace {

// lslam-train's own flags, as the command line gives them.
struct TrainFlags {
  std::vector<std::string> data, tuning;
  std::string out, resume, init, checkpoint, export_out, calibrate_model, calibrate_out;
  lslam::CalibrationRule rule;
  int dist_timeout_s = 300;
  CLI::App* export_cmd = nullptr;
  CLI::App* calibrate_cmd = nullptr;
};

void AddTrainFlags(CLI::App& app, lslam::app::CommonFlags& flags, TrainFlags& f) {
  app.add_option("--data", f.data, "flight files (HDF5, format v1); sets data.flights")->check(CLI::ExistingFile);
  app.add_option("--out", f.out, "new run folder: config.json, metrics.jsonl, checkpoints/, model.pt, PNGs");
  app.add_option("--resume", f.resume,
                 "continue the run in this folder from its last checkpoint "
                 "(its config.json, plus any --set)")
      ->check(CLI::ExistingDirectory)
      ->excludes(app.get_option("--out"))
      ->excludes(app.get_option("--config"));
  app.add_option("--init", f.init,
                 "fine-tune: start from a run folder (all networks) or a model.pt (the posterior); "
                 "sets train.init")
      ->check(CLI::ExistingPath)
      ->excludes(app.get_option("--resume"));
  f.export_cmd = lslam::app::AddSubcommand(app, flags, "export", "export a checkpoint as model.pt");
  f.export_cmd
      ->add_option("--checkpoint", f.checkpoint,
                   "run folder or checkpoint file (or a model.pt of an older "
                   "export, to stamp its weights checksum)")
      ->required()
      ->check(CLI::ExistingPath);
  f.export_cmd->add_option("--out", f.export_out, "model file to write")->required();
  f.calibrate_cmd = lslam::app::AddSubcommand(
      app, flags, "calibrate", "choose a model's view-cell threshold and uncertainty limit on tuning flights");
  f.calibrate_cmd->add_option("--model", f.calibrate_model, "exported model.pt")->required()->check(CLI::ExistingFile);
  f.calibrate_cmd
      ->add_option("--flights", f.tuning,
                   "tuning flights (HDF5; those with ground truth choose the "
                   "threshold)")
      ->required()
      ->check(CLI::ExistingFile);
  f.calibrate_cmd->add_option("--out", f.calibrate_out, "model file to write, with the calibration in its metadata")
      ->required();
  f.calibrate_cmd->add_option("--refused", f.rule.refused_fraction, "fraction of the tuning frames refused as no view")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.5));
  f.calibrate_cmd
      ->add_option("--precision", f.rule.min_precision,
                   "the least precision of the threshold on the "
                   "tuning flights (it maximises F1 above it)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  f.calibrate_cmd
      ->add_option("--threshold", f.rule.given_threshold,
                   "write this match threshold (a cosine distance) "
                   "instead of choosing it, e.g. tools/experiments/tune.sh's pick; the flights measure it")
      ->check(CLI::Range(0.0, 2.0))
      ->excludes("--precision");
  f.calibrate_cmd
      ->add_option("--max-uncertainty", f.rule.given_max_uncertainty,
                   "write this uncertainty limit "
                   "instead of choosing it; the flights measure it")
      ->check(CLI::PositiveNumber)
      ->excludes("--refused");
  app.add_option("--dist-timeout", f.dist_timeout_s,
                 "distributed runs (under torchrun): seconds a rank waits for the others before it stops "
                 "with an error")
      ->capture_default_str()
      ->check(CLI::Range(1, 86400));
}

int Calibrate(const TrainFlags& f, bool check) {
  if (check) {  // the model and every flight open; nothing is written
    const lslam::infer::PosteriorFilter filter(f.calibrate_model);
    for (const std::string& path : f.tuning) lslam::FlightReader{path};
    return lslam::kExitOk;
  }
  const auto c =
      lslam::train::CalibrateModel(f.calibrate_model, f.tuning, f.rule, lslam::EvalOptions{}, f.calibrate_out);
  spdlog::info(
      "calibrated on {} frames: latent_threshold {:.4f} (precision {:.3f}, recall {:.3f} of {} revisits), "
      "latent_max_uncertainty {:.4f} -> {}",
      c.frames, c.latent_threshold, c.precision, c.recall, c.revisits, c.latent_max_uncertainty, f.calibrate_out);
  return lslam::kExitOk;
}

int TrainRun(const TrainFlags& f, const lslam::app::CommonFlags& flags, const lslam::train::World& world) {
  std::vector<std::string> sets = flags.sets;
  if (!f.data.empty()) sets.push_back("data.flights=" + nlohmann::json(f.data).dump());
  if (!f.init.empty()) sets.push_back("train.init=" + nlohmann::json(f.init).dump());
  // Resuming: the run's own config, plus any --set of the keys a resume may change (more epochs).
  const std::string file = f.resume.empty() ? flags.config : f.resume + "/config.json";
  lslam::config::Origin origin;
  const auto config = lslam::train::LoadTrainConfig(file, sets, &origin);
  if (!f.resume.empty()) {
    lslam::train::CheckResumeChanges(lslam::config::Load<lslam::train::TrainConfig>(file), file, config, origin);
  }
  for (const auto& path : config.data.flights) {  // validate every input before any output
    const lslam::FlightReader flight(path);
    spdlog::info("{}", lslam::Summarize(flight));
    lslam::train::CheckFlightActions(flight, config.model);
    if (!lslam::HasCommands(flight.tracks())) spdlog::info("{}: no commands; trained on zeros", path);
  }
  lslam::train::CheckOpenFiles(config);
  spdlog::info("libtorch intra-op threads: {}; idle threads wait by {}", lslam::infer::TorchThreads(),
               lslam::infer::OpenMpWaiting());
  if (lslam::app::CheckOnly(flags, config)) return lslam::kExitOk;
  if (f.out.empty() && f.resume.empty()) throw lslam::ConfigError("--out: required (or --resume RUN_DIR)");
  const auto s = lslam::train::Train(config, f.resume.empty() ? f.out : f.resume, !f.resume.empty(), world,
                                     std::chrono::seconds(f.dist_timeout_s));
  spdlog::info(
      "done: {} steps in {:.0f} s, {:.0f} frames/s, {:.1f} s waiting for data; validation "
      "free energy {:.1f} -> {:.1f}; model: {}",
      s.steps, s.seconds, s.frames_per_s, s.data_wait_s, s.first_val_free_energy, s.last_val_free_energy,
      s.model.string());
  return lslam::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  lslam::infer::LimitOpenMpSpinning(argv);
  CLI::App app{"Train the latent state-space model on recorded flights; export TorchScript.", "lslam-train"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 0);
  TrainFlags f;
  AddTrainFlags(app, flags, f);

  return lslam::app::Main(app, argc, argv, flags, [&]() -> int {
    try {
      // Under torchrun (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT): one rank of a data-parallel
      // run. Its ranks on one machine share the cores, and only rank 0 logs below warn.
      const bool subcommand = *f.export_cmd || *f.calibrate_cmd;
      const auto world = subcommand ? lslam::train::World{} : lslam::train::WorldFromEnvironment();
      int threads = flags.threads;
      if (threads == 0 && world.distributed()) {
        threads = std::max(1, int(std::thread::hardware_concurrency()) / world.local_size);
      }
      if (!world.writer() && spdlog::get_level() < spdlog::level::warn) spdlog::set_level(spdlog::level::warn);
      lslam::infer::SetTorchThreads(threads);
      if (*f.export_cmd) {
        lslam::train::ExportCheckpoint(f.checkpoint, f.export_out);
        spdlog::info("exported {} -> {}", f.checkpoint, f.export_out);
        return lslam::kExitOk;
      }
      if (*f.calibrate_cmd) return Calibrate(f, flags.check);
      return TrainRun(f, flags, world);
    } catch (const c10::Error& e) {  // libtorch's messages carry a backtrace: its first line only
      throw std::runtime_error("libtorch: " + lslam::FirstLine(e.what_without_backtrace()));
    }
  });
}
