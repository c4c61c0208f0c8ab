#include "latentslam/train/trainer.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <future>
#include <limits>

#include "latentslam/util/atomic_file.h"
#include "latentslam/util/errors.h"
#include "latentslam/train/checkpoint.h"
#include "latentslam/train/export.h"
#include "latentslam/train/free_energy.h"
#include "latentslam/train/sequence_data.h"
#include "latentslam/train/training_plots.h"

namespace lslam::train {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using Json = nlohmann::json;

namespace {

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::string Duration(double s) {
  const int t = int(std::max(0.0, s));
  return t >= 3600 ? fmt::format("{}h{:02}m", t / 3600, t / 60 % 60) : fmt::format("{}m{:02}s", t / 60, t % 60);
}

// metrics.jsonl: appended row by row; on resume, rows after the checkpoint are dropped so the
// curve continues from where the checkpoint left it.
class MetricsLog {
 public:
  MetricsLog(const fs::path& path, int64_t keep_through_step) : path_(path) {
    std::vector<std::string> kept;
    if (std::ifstream in(path); in) {
      for (std::string line; std::getline(in, line);) {
        const Json row = Json::parse(line, nullptr, false);
        if (!row.is_discarded() && row.value("step", int64_t(0)) <= keep_through_step) {
          kept.push_back(line);
          rows_.push_back(row);
        }
      }
    }
    std::string text;
    for (const auto& l : kept) text += l + "\n";
    WriteFileAtomically(path, text);
    out_.open(path, std::ios::app);
  }
  void Add(const Json& row) {
    out_ << row.dump() << "\n";
    out_.flush();
    rows_.push_back(row);
  }
  const std::vector<Json>& rows() const { return rows_; }

 private:
  fs::path path_;
  std::ofstream out_;
  std::vector<Json> rows_;
};

struct Split {
  std::vector<FlightFrames> train, validation;
};

// The last val_fraction of the flights (at least one when there are two or more) validate.
Split LoadFlights(const TrainConfig& c) {
  const size_t n = c.data.flights.size();
  size_t val = n >= 2 ? std::max<size_t>(1, size_t(std::lround(c.train.val_fraction * double(n)))) : 0;
  if (c.train.val_fraction == 0) val = 0;
  val = std::min(val, n - 1);
  Split s;
  for (size_t i = 0; i < n; ++i) {
    (i + val < n ? s.train : s.validation).push_back(LoadFlightFrames(c.data.flights[i], c.model));
    spdlog::info("{} {}: {} frames", i + val < n ? "train" : "validate", c.data.flights[i],
                 (i + val < n ? s.train : s.validation).back().images.size(0));
  }
  if (s.validation.empty()) {  // one flight: validate on its last 15 %
    FlightFrames& f = s.train.front();
    const int64_t total = f.images.size(0);
    const int64_t cut = total - std::max<int64_t>(c.train.sequence_length, total * 15 / 100);
    s.validation.push_back({f.path + " (last frames)", f.images.narrow(0, cut, total - cut),
                            f.prev_actions.narrow(0, cut, total - cut)});
    f.images = f.images.narrow(0, 0, cut);
    f.prev_actions = f.prev_actions.narrow(0, 0, cut);
    spdlog::warn("one flight only: validating on its last {} frames", total - cut);
  }
  return s;
}

FreeEnergy Evaluate(StateSpaceModel& model, const std::vector<Batch>& batches, const SequenceOptions& so) {
  torch::NoGradGuard no_grad;
  model->eval();
  double kl = 0, nll = 0, n = 0;
  for (const auto& b : batches) {
    const FreeEnergy f = SequenceFreeEnergy(model, b.frames, b.prev_actions, so);
    const double w = double(b.frames.size(0));
    kl += f.kl.item<double>() * w;
    nll += f.nll.item<double>() * w;
    n += w;
  }
  model->train();
  FreeEnergy out;
  out.kl = torch::tensor(kl / n);
  out.nll = torch::tensor(nll / n);
  out.total = so.kl_weight * out.kl + out.nll;
  return out;
}

}  // namespace

TrainSummary Train(const TrainConfig& c, const fs::path& run_dir, bool resume) {
  const auto t_start = Clock::now();
  if (!resume && fs::exists(CheckpointPath(run_dir))) {
    throw ConfigError(run_dir.string() + ": already holds a training run; use --resume " +
                      run_dir.string() + " or another --out");
  }
  config::WriteResolved(run_dir.string(), config::ToJson(c));
  if (c.data.flights.empty()) throw ConfigError("data.flights: no flights to train on (--data)");
  torch::manual_seed(c.train.seed);

  const Split data = LoadFlights(c);
  WindowSampler sampler(data.train, c.train.sequence_length, c.train.batch_size, c.train.seed);
  if (sampler.batches() == 0) {
    throw ConfigError("train.batch_size: " + std::to_string(c.train.batch_size) + " windows of " +
                      std::to_string(c.train.sequence_length) + " frames do not fit in the " +
                      std::to_string(sampler.windows()) + " windows of the training flights");
  }
  WindowSampler val_sampler(data.validation, c.train.sequence_length, c.train.batch_size, c.train.seed);
  const std::vector<Batch> val_batches = val_sampler.FixedBatches(c.train.val_windows);
  if (val_batches.empty()) throw ConfigError("validation flights shorter than train.sequence_length");

  StateSpaceModel model(c.model);
  int64_t parameters = 0;
  for (const auto& p : model->parameters()) parameters += p.numel();
  spdlog::info("model: {} parameters", parameters);
  const auto& o = c.train.optimizer;
  torch::optim::Adam optimizer(model->parameters(), torch::optim::AdamOptions(o.lr)
                                                        .betas({o.beta1, o.beta2})
                                                        .amsgrad(o.amsgrad));
  Progress progress;
  if (resume) {
    progress = LoadCheckpoint(CheckpointPath(run_dir), model, &optimizer);
    spdlog::info("resuming {} at step {} (epoch {}, batch {})", run_dir.string(), progress.step,
                 progress.epoch + 1, progress.batch);
  }
  MetricsLog metrics(run_dir / "metrics.jsonl", resume ? progress.step : -1);
  const std::string config_json = config::ToJson(c).dump();
  const SequenceOptions so{c.train.observation_std, c.train.kl_weight};
  const int64_t per_epoch = int64_t(sampler.batches());
  const int64_t total_steps = c.train.max_steps > 0 ? std::min<int64_t>(c.train.max_steps, per_epoch * c.train.epochs)
                                                    : per_epoch * c.train.epochs;
  const int64_t frames_per_step = int64_t(c.train.batch_size) * c.train.sequence_length;
  const bool tty = isatty(fileno(stderr)) != 0;
  int64_t val_windows = 0;
  for (const auto& b : val_batches) val_windows += b.frames.size(0);
  spdlog::info("{} training windows ({} batches per epoch), {} validation windows; {} steps",
               sampler.windows(), per_epoch, val_windows, total_steps);

  TrainSummary summary;
  double step_seconds = 0, wait_seconds = 0;
  double window_fe = 0, window_kl = 0, window_nll = 0, window_time = 0;
  int window_n = 0;
  double epoch_fe = 0, epoch_kl = 0, epoch_nll = 0, epoch_seconds = 0;
  int epoch_n = 0;
  bool first_val = true;
  const auto checkpoint = [&] { SaveCheckpoint(CheckpointPath(run_dir), model, optimizer, progress, config_json); };
  // Validation: a metrics row with the epoch's training means and the validation free energy.
  const auto validate = [&] {
    const FreeEnergy v = Evaluate(model, val_batches, so);
    const double vfe = v.total.item<double>();
    if (tty && progress.step > 0) std::fprintf(stderr, "\n");
    spdlog::info("validation at step {}: free energy {:.2f} (kl {:.3f}, nll {:.2f})", progress.step, vfe,
                 v.kl.item<double>(), v.nll.item<double>());
    Json row = {{"step", progress.step}, {"epoch", progress.epoch + (progress.batch > 0 ? 1 : 0)},
                {"val_free_energy", vfe}, {"val_kl", v.kl.item<double>()}, {"val_nll", v.nll.item<double>()}};
    if (epoch_n > 0) {
      row["free_energy"] = epoch_fe / epoch_n;
      row["kl"] = epoch_kl / epoch_n;
      row["nll"] = epoch_nll / epoch_n;
      row["frames_per_s"] = double(epoch_n * frames_per_step) / epoch_seconds;
    }
    metrics.Add(row);
    if (first_val) summary.first_val_free_energy = vfe, first_val = false;
    summary.last_val_free_energy = vfe;
    summary.steps += epoch_n;
    epoch_fe = epoch_kl = epoch_nll = epoch_seconds = 0;
    epoch_n = 0;
  };
  if (!resume) validate();  // the untrained model's, so a run shows how far it got

  // Epochs since the best validation free energy (from the metrics, so it survives a resume).
  const auto epochs_since_best = [&] {
    double best = std::numeric_limits<double>::infinity();
    int since = 0;
    for (const auto& row : metrics.rows()) {
      if (!row.contains("val_free_energy")) continue;
      const double v = row["val_free_energy"].get<double>();
      since = v < best ? 0 : since + 1;
      best = std::min(best, v);
    }
    return since;
  };
  const auto stop_early = [&] { return c.train.patience > 0 && epochs_since_best() >= c.train.patience; };
  while (progress.step < total_steps && !stop_early()) {
    sampler.StartEpoch(int(progress.epoch));
    std::future<Batch> next;
    const auto fetch = [&](int64_t i) { return std::async(std::launch::async, [&sampler, i] { return sampler.Get(size_t(i)); }); };
    if (progress.batch < per_epoch) next = fetch(progress.batch);
    while (progress.batch < per_epoch && progress.step < total_steps) {
      const auto t0 = Clock::now();
      Batch batch = next.get();
      const auto t1 = Clock::now();
      if (progress.batch + 1 < per_epoch) next = fetch(progress.batch + 1);

      optimizer.zero_grad();
      const FreeEnergy f = SequenceFreeEnergy(model, batch.frames, batch.prev_actions, so);
      const double fe = f.total.item<double>(), kl = f.kl.item<double>(), nll = f.nll.item<double>();
      if (!std::isfinite(fe)) {
        if (next.valid()) next.wait();
        throw std::runtime_error(fmt::format(
            "non-finite free energy at step {} (kl {}, nll {}); stopped. The last good checkpoint "
            "is {} (step {} or earlier); lower train.optimizer.lr or set train.optimizer.grad_clip",
            progress.step + 1, kl, nll, CheckpointPath(run_dir).string(), progress.step));
      }
      f.total.backward();
      if (o.grad_clip > 0) torch::nn::utils::clip_grad_norm_(model->parameters(), o.grad_clip);
      optimizer.step();
      const auto t2 = Clock::now();
      ++progress.step;
      ++progress.batch;
      wait_seconds += Seconds(t0, t1);
      step_seconds += Seconds(t0, t2);
      window_fe += fe, window_kl += kl, window_nll += nll, window_time += Seconds(t0, t2), ++window_n;
      epoch_fe += fe, epoch_kl += kl, epoch_nll += nll, epoch_seconds += Seconds(t0, t2), ++epoch_n;

      if (progress.step % c.train.log_every == 0 || progress.step == total_steps) {
        const double fps = double(window_n * frames_per_step) / window_time;
        metrics.Add({{"step", progress.step}, {"epoch", progress.epoch + 1}, {"free_energy", window_fe / window_n},
                     {"kl", window_kl / window_n}, {"nll", window_nll / window_n}, {"frames_per_s", fps},
                     {"data_wait_ms", 1000.0 * Seconds(t0, t1)}});
        const double eta = double(total_steps - progress.step) * window_time / window_n;
        const int filled = int(30 * progress.step / total_steps);
        const std::string line = fmt::format(
            "step {:>6}/{} [{}{}] epoch {} | F {:.1f} (kl {:.2f}, nll {:.1f}) | {:.0f} frames/s | ETA {}",
            progress.step, total_steps, std::string(size_t(filled), '#'), std::string(size_t(30 - filled), '.'),
            progress.epoch + 1, window_fe / window_n, window_kl / window_n, window_nll / window_n, fps, Duration(eta));
        std::fprintf(stderr, tty ? "\r%s" : "%s\n", line.c_str());
        window_fe = window_kl = window_nll = window_time = 0;
        window_n = 0;
      }
      if (progress.step % c.train.checkpoint_every == 0) checkpoint();
    }
    if (next.valid()) next.wait();
    if (progress.batch >= per_epoch) {  // the epoch is complete: validate
      validate();
      ++progress.epoch;
      progress.batch = 0;
      ++summary.epochs;
    }
    checkpoint();
  }
  if (progress.batch > 0) validate();  // stopped by train.max_steps inside an epoch
  if (stop_early()) {
    spdlog::info("early stop at epoch {}: validation free energy has not improved for {} epochs", progress.epoch,
                 c.train.patience);
  }

  // The end: model.pt and the pictures.
  summary.model = run_dir / "model.pt";
  ExportPosterior(model, ExportMetadata(c, progress.step), summary.model);
  std::vector<CurvePoint> train_curve, val_curve;
  for (const auto& row : metrics.rows()) {
    (row.contains("val_free_energy") ? val_curve : train_curve)
        .push_back({double(row["step"]), double(row[row.contains("val_free_energy") ? "val_free_energy" : "free_energy"])});
  }
  WriteLossCurves(run_dir / "loss.png", train_curve, val_curve);
  {
    torch::NoGradGuard no_grad;
    model->eval();
    const Batch& b = val_batches.front();
    const int64_t k = std::min<int64_t>(4, b.frames.size(0));
    const auto frames = b.frames.narrow(0, 0, k), actions = b.prev_actions.narrow(0, 0, k);
    torch::Tensor recon;
    SequenceFreeEnergy(model, frames, actions, so, &recon);
    const int observed = std::max(1, c.train.sequence_length / 2);
    WriteReconstructions(run_dir / "reconstructions.png", frames, recon,
                         OpenLoopPrediction(model, frames, actions, observed), observed, c.model);
  }
  summary.frames_per_s = step_seconds > 0 ? double(summary.steps * frames_per_step) / step_seconds : 0;
  summary.data_wait_s = wait_seconds;
  summary.seconds = Seconds(t_start, Clock::now());
  return summary;
}

}  // namespace lslam::train
