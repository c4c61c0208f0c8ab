#include "latentslam/train/trainer.h"

#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <future>
#include <iterator>
#include <limits>
#include <optional>

#include "latentslam/io/event_file.h"
#include "latentslam/train/checkpoint.h"
#include "latentslam/train/compute_format.h"
#include "latentslam/train/export.h"
#include "latentslam/train/free_energy.h"
#include "latentslam/train/initial_weights.h"
#include "latentslam/train/place_loss.h"
#include "latentslam/train/sequence_data.h"
#include "latentslam/train/training_plots.h"
#include "latentslam/util/atomic_file.h"
#include "latentslam/util/checksum.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/json_integer.h"
#include "latentslam/util/progress.h"

namespace lslam::train {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using Json = nlohmann::json;

namespace {

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// metrics.jsonl's rows through `keep_through_step` (none when negative: a run from the start).
// The trainer writes one JSON object of numbers per line, "step" a whole number; any other line
// is a DataError naming the file and the line, except a last line cut short (no newline after
// it, as a kill or a full disk can leave), which is dropped.
std::vector<Json> ReadMetrics(const fs::path& path, int64_t keep_through_step) {
  std::vector<Json> rows;
  std::ifstream in(path, std::ios::binary);
  if (keep_through_step < 0 || !in) return rows;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t line_number = 0;
  for (size_t begin = 0; begin < text.size();) {
    const size_t end = std::min(text.find('\n', begin), text.size());
    const std::string line = text.substr(begin, end - begin);
    const bool cut_short = end == text.size();
    begin = end + 1;
    ++line_number;
    const auto bad = [&](const std::string& problem) {
      return DataError(path.string() + ": line " + std::to_string(line_number) + ": " + problem);
    };
    Json row = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (row.is_discarded()) {
      if (cut_short) {
        spdlog::warn("{}: line {}: cut short; dropped", path.string(), line_number);
        break;
      }
      throw bad("not JSON (" + Printable(line, 40) + ")");
    }
    if (!row.is_object()) throw bad("not a JSON object (" + Printable(line, 40) + ")");
    if (!row.contains("step")) throw bad("step: missing");
    int64_t step = 0;
    try {
      step = JsonInteger(row["step"], 0, kMaxProgressSteps);
    } catch (const std::runtime_error& e) {
      throw bad(std::string("step: ") + e.what());
    }
    if (step > keep_through_step) continue;  // after the checkpoint: trained again
    for (const auto& [key, value] : row.items()) {
      if (!value.is_number()) throw bad(Printable(key, 40) + ": expected a number, got " + Printable(value.dump(), 40));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

// metrics.jsonl: appended row by row; on resume, rows after the checkpoint are dropped so the
// curve continues from where the checkpoint left it. Ranks other than 0 keep the rows in memory
// only (early stopping reads them) and write nothing.
//
// Each row also goes to TensorBoard's format (io/event_file.h), a new event file per invocation
// beside metrics.jsonl (a resumed one starts its session past the checkpoint's step): a step's row as train/<key>, an
// epoch's row as validation/<key> (its val_* values) and epoch/<key> (the epoch's means).
class MetricsLog {
 public:
  MetricsLog(const fs::path& path, std::vector<Json> kept, bool write, int64_t start_step)
      : path_(path), write_(write), rows_(std::move(kept)) {
    if (!write_) return;
    std::string text;
    for (const auto& row : rows_) text += row.dump() + "\n";
    WriteFileAtomically(path, text);
    out_.open(path, std::ios::app);
    events_.emplace(path.parent_path(), start_step);
  }
  void Add(const Json& row) {
    rows_.push_back(row);
    if (!write_) return;
    errno = 0;
    out_ << row.dump() << "\n";
    out_.flush();
    if (!out_) throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno != 0 ? errno : EIO));
    const bool epoch = row.contains("val_free_energy");
    for (const auto& [key, value] : row.items()) {
      if (!value.is_number() || key == "step" || key == "epoch" || key == "world_size") continue;
      const std::string tag =
          key.rfind("val_", 0) == 0 ? "validation/" + key.substr(4) : (epoch ? "epoch/" : "train/") + key;
      events_->AddScalar(tag, value.get<double>(), row["step"].get<int64_t>());
    }
  }
  const std::vector<Json>& rows() const { return rows_; }
  // An image for TensorBoard (a PNG file written beside), at `step`.
  void AddImage(const std::string& tag, const fs::path& png, int64_t step) {
    if (!write_) return;
    std::ifstream in(png, std::ios::binary);
    events_->AddPngImage(tag, std::string(std::istreambuf_iterator<char>(in), {}), step);
  }

 private:
  fs::path path_;
  bool write_;
  std::ofstream out_;
  std::optional<EventFileWriter> events_;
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
  int64_t frames = 0;
  for (size_t i = 0; i < n; ++i) {
    auto& part = i + val < n ? s.train : s.validation;
    part.push_back(LoadFlightFrames(c.data.flights[i], c.model, i, c.data.stream));
    frames += part.back().frames.size();
    spdlog::info("{} {}: {} frames", i + val < n ? "train" : "validate", c.data.flights[i], part.back().frames.size());
  }
  const double gib = double(frames) * 3 * c.model.image_size * c.model.image_size * sizeof(float) / double(1 << 30);
  spdlog::info(c.data.stream ? "{} frames ({:.2f} GiB preprocessed), streamed from their files"
                             : "{} frames held in memory ({:.2f} GiB; data.stream reads them per batch instead)",
               frames, gib);
  if (s.validation.empty()) {  // one flight: validate on its last 15 %
    FlightFrames& f = s.train.front();
    const int64_t total = f.frames.size();
    if (total < 2 * int64_t(c.train.sequence_length)) {
      throw ConfigError("train.sequence_length: " + std::to_string(c.train.sequence_length) +
                        " frames: the one flight " + c.data.flights.front() + " has " + std::to_string(total) +
                        " frames, too few for a training and a validation window; lower train.sequence_length or "
                        "add flights");
    }
    const int64_t cut = total - std::max<int64_t>(c.train.sequence_length, total * 15 / 100);
    s.validation.push_back({f.path + " (last frames)", f.frames.Slice(cut, total - cut),
                            f.prev_actions.narrow(0, cut, total - cut),
                            f.place.Slice(size_t(cut), size_t(total - cut))});
    f.frames = f.frames.Slice(0, cut);
    f.prev_actions = f.prev_actions.narrow(0, 0, cut);
    f.place = f.place.Slice(0, size_t(cut));
    spdlog::warn("one flight only: validating on its last {} frames", total - cut);
  }
  return s;
}

// The validation free energy. Every rank draws each batch's noise whole and scores its own shard
// of the windows; the sums over the ranks give the single-process value.
FreeEnergy Evaluate(StateSpaceModel& model, const std::vector<Batch>& batches, const SequenceOptions& so,
                    Communicator& comm) {
  torch::NoGradGuard no_grad;
  model->eval();
  double kl = 0, nll = 0, n = 0;
  for (const auto& b : batches) {
    const torch::Tensor noise = SampleNoise(b.frames.size(0), b.frames.size(1), model->options);
    const Shard s = ShardOf(b.frames.size(0), comm.world());
    if (s.size() == 0) continue;
    const FreeEnergy f =
        SequenceFreeEnergy(model, b.frames.narrow(0, s.begin, s.size()), b.prev_actions.narrow(0, s.begin, s.size()),
                           noise.narrow(1, s.begin, s.size()), so);
    const double w = double(s.size());
    kl += f.kl.item<double>() * w;
    nll += f.nll.item<double>() * w;
    n += w;
  }
  model->train();
  const std::vector<double> sums = comm.Sum({kl, nll, n});
  FreeEnergy out;
  out.kl = torch::tensor(sums[0] / sums[2]);
  out.nll = torch::tensor(sums[1] / sums[2]);
  out.total = so.kl_weight * out.kl + out.nll;
  return out;
}

// Sums of the training steps' losses and times over a stretch of steps: the log window and
// the epoch.
struct RunningMeans {
  double free_energy = 0, kl = 0, nll = 0, place = 0, seconds = 0;
  int count = 0;

  void Add(double fe, double k, double n, double p, double s) {
    free_energy += fe, kl += k, nll += n, place += p, seconds += s, ++count;
  }
  void Reset() { *this = RunningMeans{}; }
  double mean_free_energy() const { return free_energy / count; }
  double mean_kl() const { return kl / count; }
  double mean_nll() const { return nll / count; }
  double mean_place() const { return place / count; }
  double frames_per_s(int64_t frames_per_step) const { return double(count * frames_per_step) / seconds; }
};

// Epochs since the best validation free energy (from the metrics, so it survives a resume).
int EpochsSinceBest(const std::vector<Json>& rows) {
  double best = std::numeric_limits<double>::infinity();
  int since = 0;
  for (const auto& row : rows) {
    if (!row.contains("val_free_energy")) continue;
    const double v = row["val_free_energy"].get<double>();
    since = v < best ? 0 : since + 1;
    best = std::min(best, v);
  }
  return since;
}

// The reconstructions and open-loop predictions of the first validation windows.
void WriteReconstructionSample(StateSpaceModel& model, const Batch& b, const SequenceOptions& so, const TrainConfig& c,
                               const fs::path& out) {
  torch::NoGradGuard no_grad;
  model->eval();
  const int64_t k = std::min<int64_t>(4, b.frames.size(0));
  const auto frames = b.frames.narrow(0, 0, k), actions = b.prev_actions.narrow(0, 0, k);
  torch::Tensor recon;
  SequenceFreeEnergy(model, frames, actions, SampleNoise(k, frames.size(1), c.model), so, &recon);
  const int observed = std::max(1, c.train.sequence_length / 2);
  WriteReconstructions(out, frames, recon, OpenLoopPrediction(model, frames, actions, observed), observed, c.model);
}

// What one training loop steps through and reports to, all set up by Train before it and
// outliving it.
struct LoopParts {
  StateSpaceModel& model;
  torch::optim::Adam& optimizer;
  WindowSampler& sampler;
  const std::vector<Batch>& validation;
  MetricsLog& metrics;
  Communicator& comm;
};

// The optimisation loop of one Train call: epochs of steps from `start`, the progress line and
// metrics rows, validation, checkpoints, and the run's summary. Each rank steps on its shard of
// every batch; only rank 0 writes.
class TrainingLoop {
 public:
  TrainingLoop(const TrainConfig& c, fs::path run_dir, const LoopParts& parts, const Progress& start)
      : c_(c),
        run_dir_(std::move(run_dir)),
        p_(parts),
        progress_(start),
        shard_(ShardOf(c.train.batch_size, p_.comm.world())),
        writer_(p_.comm.world().writer()),
        config_json_(config::ToJson(c).dump()),
        so_{c.train.observation_std, c.train.kl_weight},
        per_epoch_(int64_t(p_.sampler.batches())),
        total_steps_(c.train.max_steps > 0 ? std::min<int64_t>(c.train.max_steps, per_epoch_ * c.train.epochs)
                                           : per_epoch_ * c.train.epochs),
        frames_per_step_(int64_t(c.train.batch_size) * c.train.sequence_length),
        progress_line_(writer_ && spdlog::should_log(spdlog::level::info)),
        tty_(progress_line_ && isatty(fileno(stderr)) != 0) {}

  const Progress& progress() const { return progress_; }
  TrainSummary& summary() { return summary_; }
  int64_t total_steps() const { return total_steps_; }
  int64_t per_epoch() const { return per_epoch_; }
  int64_t frames_per_step() const { return frames_per_step_; }
  const SequenceOptions& sequence_options() const { return so_; }
  double step_seconds() const { return step_seconds_; }
  double wait_seconds() const { return wait_seconds_; }
  bool finished() const { return progress_.step >= total_steps_; }
  bool StopEarly() const { return c_.train.patience > 0 && EpochsSinceBest(p_.metrics.rows()) >= c_.train.patience; }

  void Checkpoint() {
    if (writer_) SaveCheckpoint(CheckpointPath(run_dir_), p_.model, p_.optimizer, progress_, config_json_);
  }

  // Validation: a metrics row with the epoch's training means and the validation free energy.
  void Validate() {
    const FreeEnergy v = Evaluate(p_.model, p_.validation, so_, p_.comm);
    const double vfe = v.total.item<double>();
    if (tty_ && progress_.step > 0) std::fprintf(stderr, "\n");
    spdlog::info("validation at step {}: free energy {:.2f} (kl {:.3f}, nll {:.2f})", progress_.step, vfe,
                 v.kl.item<double>(), v.nll.item<double>());
    Json row = {{"step", progress_.step},          {"epoch", progress_.epoch + (progress_.batch > 0 ? 1 : 0)},
                {"val_free_energy", vfe},          {"val_kl", v.kl.item<double>()},
                {"val_nll", v.nll.item<double>()}, {"world_size", p_.comm.world().size}};
    if (epoch_.count > 0) {
      row["free_energy"] = epoch_.mean_free_energy();
      row["kl"] = epoch_.mean_kl();
      row["nll"] = epoch_.mean_nll();
      if (c_.train.place.weight > 0) row["place"] = epoch_.mean_place();
      row["frames_per_s"] = epoch_.frames_per_s(frames_per_step_);
    }
    p_.metrics.Add(row);
    if (first_val_) summary_.first_val_free_energy = vfe, first_val_ = false;
    summary_.last_val_free_energy = vfe;
    summary_.steps += epoch_.count;
    epoch_.Reset();
  }

  // The rest of the current epoch (all of it unless resumed inside it, at most to the last
  // step), validated when complete, then a checkpoint.
  void RunEpoch() {
    p_.sampler.StartEpoch(int(progress_.epoch));
    std::future<Batch> next;
    const auto fetch = [this](int64_t i) {
      return std::async(std::launch::async, [&sampler = p_.sampler, i, s = shard_] {
        return sampler.Get(size_t(i), size_t(s.begin), size_t(s.size()));
      });
    };
    if (progress_.batch < per_epoch_) next = fetch(progress_.batch);
    while (progress_.batch < per_epoch_ && progress_.step < total_steps_) {
      const auto t0 = Clock::now();
      Batch batch = next.get();
      const auto t1 = Clock::now();
      if (progress_.batch + 1 < per_epoch_) next = fetch(progress_.batch + 1);
      Step(batch, next);
      const auto t2 = Clock::now();
      ++progress_.step;
      ++progress_.batch;
      wait_seconds_ += Seconds(t0, t1);
      step_seconds_ += Seconds(t0, t2);
      window_.Add(fe_, kl_, nll_, place_, Seconds(t0, t2));
      epoch_.Add(fe_, kl_, nll_, place_, Seconds(t0, t2));
      if (progress_.step % c_.train.log_every == 0 || progress_.step == total_steps_) Log(Seconds(t0, t1));
      if (progress_.step % c_.train.checkpoint_every == 0) Checkpoint();
    }
    if (next.valid()) next.wait();
    if (progress_.batch >= per_epoch_) {  // the epoch is complete: validate
      Validate();
      ++progress_.epoch;
      progress_.batch = 0;
      ++summary_.epochs;
    }
    Checkpoint();
  }

 private:
  // One optimiser step on the free energy of the global batch (this rank's shard, gradients
  // averaged over the ranks); stops the run on a non-finite one. Every rank draws the whole
  // batch's noise, so the ranks stay in step with the single-process run and with each other.
  void Step(const Batch& batch, std::future<Batch>& next) {
    p_.optimizer.zero_grad();
    const torch::Tensor noise = SampleNoise(c_.train.batch_size, c_.train.sequence_length, c_.model);
    const FreeEnergy f = [&] {
      const PrecisionScope precision(c_.train.precision);
      return SequenceFreeEnergy(p_.model, batch.frames, batch.prev_actions,
                                noise.narrow(1, shard_.begin, shard_.size()), so_);
    }();
    // The place loss, on this rank's windows only (its pairs: sequence_data.h, PairPlaces).
    const PlaceLoss place = c_.train.place.weight > 0 ? WindowPlaceLoss(f.last_mean, batch.ends, c_.train.place)
                                                      : PlaceLoss{torch::zeros({})};
    (f.total + c_.train.place.weight * place.loss).backward();
    std::vector<double> losses = {f.total.item<double>(), f.kl.item<double>(), f.nll.item<double>(),
                                  place.loss.item<double>()};
    p_.comm.AverageGradients(p_.model->parameters(), losses);
    fe_ = losses[0], kl_ = losses[1], nll_ = losses[2], place_ = losses[3];
    if (!std::isfinite(fe_)) {
      if (next.valid()) next.wait();
      throw std::runtime_error(
          fmt::format("non-finite free energy at step {} (kl {}, nll {}); stopped. The last good checkpoint "
                      "is {} (step {} or earlier); lower train.optimizer.lr or set train.optimizer.grad_clip",
                      progress_.step + 1, kl_, nll_, CheckpointPath(run_dir_).string(), progress_.step));
    }
    if (c_.train.optimizer.grad_clip > 0) {
      torch::nn::utils::clip_grad_norm_(p_.model->parameters(), c_.train.optimizer.grad_clip);
    }
    p_.optimizer.step();
  }

  // A metrics row with the log window's means, and the progress line.
  void Log(double data_wait_s) {
    const double fps = window_.frames_per_s(frames_per_step_);
    Json row = {{"step", progress_.step},
                {"epoch", progress_.epoch + 1},
                {"free_energy", window_.mean_free_energy()},
                {"kl", window_.mean_kl()},
                {"nll", window_.mean_nll()},
                {"frames_per_s", fps},
                {"data_wait_ms", 1000.0 * data_wait_s},
                {"world_size", p_.comm.world().size}};
    if (p_.comm.world().distributed()) {  // per step, over the log window
      row["comm_ms"] = 1000.0 * p_.comm.traffic().seconds / window_.count;
      row["allreduce_bytes"] = p_.comm.traffic().bytes / window_.count;
      p_.comm.ResetTraffic();
    }
    if (c_.train.place.weight > 0) row["place"] = window_.mean_place();
    p_.metrics.Add(row);
    const double eta = double(total_steps_ - progress_.step) * window_.seconds / window_.count;
    const std::string line = fmt::format(
        "step {:>6}/{} [{}] epoch {} | F {:.1f} (kl {:.2f}, nll {:.1f}) | {:.0f} frames/s | ETA {}", progress_.step,
        total_steps_, ProgressBar(double(progress_.step) / double(total_steps_), 30), progress_.epoch + 1,
        window_.mean_free_energy(), window_.mean_kl(), window_.mean_nll(), fps, FormatDuration(eta));
    if (progress_line_) std::fprintf(stderr, tty_ ? "\r%s" : "%s\n", line.c_str());
    window_.Reset();
  }

  const TrainConfig& c_;
  const fs::path run_dir_;
  const LoopParts p_;
  Progress progress_;
  TrainSummary summary_;
  const Shard shard_;
  const bool writer_;
  const std::string config_json_;
  const SequenceOptions so_;
  const int64_t per_epoch_, total_steps_, frames_per_step_;
  const bool progress_line_;  // rank 0 at --log-level info or below
  const bool tty_;
  RunningMeans window_, epoch_;
  double step_seconds_ = 0, wait_seconds_ = 0;
  double fe_ = 0, kl_ = 0, nll_ = 0, place_ = 0;  // the last step's
  bool first_val_ = true;
};

// Whether the run resumes: `run_dir` must hold a checkpoint to resume (else the run starts over
// with its config, with a warning) and none to start; there must be flights and a global batch
// the ranks share; a resume removes a killed writer's temporaries and may change only what
// train_config.h lets it.
bool PrepareRunFolder(const TrainConfig& c, const fs::path& run_dir, bool resume_requested, const World& world) {
  // A run stopped before its first checkpoint has only its config: it starts again from step 0.
  const fs::path checkpoint = CheckpointPath(run_dir);
  const bool resume = resume_requested && fs::exists(checkpoint);
  if (resume_requested && !resume) {
    spdlog::warn("{}: no checkpoint yet (stopped before the first one): training from the start with its config.json",
                 run_dir.string());
  }
  if (!resume_requested && fs::exists(checkpoint)) {
    throw ConfigError(run_dir.string() + ": already holds a training run; use --resume " + run_dir.string() +
                      " or another --out");
  }
  if (c.data.flights.empty()) throw ConfigError("data.flights: no flights to train on (--data)");
  CheckGlobalBatch(c.train.batch_size, world);
  if (resume_requested && world.writer()) {  // temporaries of a writer killed with kill -9
    const int stale = RemoveStaleTemporaries(run_dir) + RemoveStaleTemporaries(checkpoint.parent_path());
    if (stale > 0) spdlog::info("{}: removed {} temporary files left by a killed run", run_dir.string(), stale);
  }
  if (resume) {  // the run's own training: only what a resume may change differs (train_config.h)
    config::Document saved;
    saved.json = Json::parse(ReadCheckpointConfig(checkpoint), nullptr, /*allow_exceptions=*/false);
    saved.origin.file = checkpoint.string() + " (config)";
    if (saved.json.is_discarded()) throw DataError(checkpoint.string() + ": config: not valid JSON");
    CheckResumeChanges(config::Parse<TrainConfig>(saved), checkpoint.string(), c,
                       config::Origin{(run_dir / "config.json").string(), {}});
  }
  return resume;
}

// Fails unless `sampler` yields at least one batch of the training windows.
void CheckBatchesFit(const TrainConfig& c, const WindowSampler& sampler) {
  if (sampler.batches() > 0) return;
  std::string flights;
  for (const auto& f : c.data.flights) flights += (flights.empty() ? "" : ", ") + f;
  throw ConfigError("train.batch_size: " + std::to_string(c.train.batch_size) + " windows of " +
                    std::to_string(c.train.sequence_length) + " frames (train.sequence_length) do not fit in the " +
                    std::to_string(sampler.windows()) + " training windows of " + flights +
                    " (after the validation split); lower train.batch_size or train.sequence_length, or add flights");
}

// A checkpoint's progress, checked against this run's batches per epoch (step = epoch x batches +
// batch), loaded into `model` and `optimizer`.
Progress ResumeFrom(const fs::path& checkpoint, const fs::path& run_dir, int64_t per_epoch, StateSpaceModel& model,
                    torch::optim::Adam& optimizer) {
  const Progress progress = LoadCheckpoint(checkpoint, model, &optimizer);
  if (!(progress.batch < per_epoch && progress.epoch <= progress.step / per_epoch &&
        progress.step - progress.epoch * per_epoch == progress.batch)) {
    throw DataError(
        fmt::format("{}: progress: step {} (epoch {}, batch {}) does not fit this run's {} batches per "
                    "epoch (step = epoch x {} + batch)",
                    checkpoint.string(), progress.step, progress.epoch, progress.batch, per_epoch, per_epoch));
  }
  spdlog::info("resuming {} at step {} (epoch {}, batch {})", run_dir.string(), progress.step, progress.epoch + 1,
               progress.batch);
  return progress;
}

// Every rank checks that it runs rank 0's training (config, checkpoint step, metrics rows), then
// takes rank 0's parameters and buffers.
void JoinRanks(const TrainConfig& c, const World& world, const Progress& progress, size_t metrics_rows,
               StateSpaceModel& model, Communicator& comm) {
  const std::string config_json = config::ToJson(c).dump();
  const std::vector<int64_t> mine = {
      int64_t(std::stoull(Fnv1a64().Add(config_json.data(), config_json.size()).hex(), nullptr, 16)), progress.step,
      int64_t(metrics_rows)};
  const std::vector<int64_t> rank0 = comm.BroadcastValues(mine);
  if (comm.Sum({rank0 != mine ? 1.0 : 0.0})[0] > 0) {
    throw ConfigError(fmt::format(
        "{}: the ranks run different trainings (config checksum, checkpoint step {} vs rank 0's {}, metrics rows "
        "{} vs {}): every rank needs the same command line and, to resume, the run folder on storage every rank "
        "sees",
        world.name(), mine[1], rank0[1], mine[2], rank0[2]));
  }
  std::vector<torch::Tensor> state = model->parameters();
  for (const auto& b : model->buffers()) state.push_back(b);
  comm.Broadcast(state);
  spdlog::info("distributed: {} ranks, {} windows each per step (global batch {})", world.size,
               c.train.batch_size / world.size, c.train.batch_size);
  comm.ResetTraffic();
}

}  // namespace

void CheckOpenFiles(const TrainConfig& c) {
  if (!c.data.stream) return;
  constexpr rlim_t kMargin = 64;
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return;
  const rlim_t needed = rlim_t(c.data.flights.size()) + kMargin;
  if (limit.rlim_cur != RLIM_INFINITY && limit.rlim_cur < needed) {
    limit.rlim_cur = limit.rlim_max;
    if (setrlimit(RLIMIT_NOFILE, &limit) != 0) getrlimit(RLIMIT_NOFILE, &limit);
  }
  if (limit.rlim_cur != RLIM_INFINITY && limit.rlim_cur < needed) {
    throw ConfigError(
        fmt::format("data.stream: {} flights keep {} files open, above the open-file limit {} (ulimit -n, hard limit "
                    "included; {} are kept for the rest): raise it, or train them in memory (data.stream false)",
                    c.data.flights.size(), c.data.flights.size(), limit.rlim_cur, kMargin));
  }
}

TrainSummary Train(const TrainConfig& c, const fs::path& run_dir, bool resume_requested, const World& world,
                   std::chrono::milliseconds timeout) {
  const auto t_start = Clock::now();
  CheckOpenFiles(c);
  const bool resume = PrepareRunFolder(c, run_dir, resume_requested, world);
  torch::manual_seed(c.train.seed);  // the same on every rank: the ranks draw the same noise

  const Split data = LoadFlights(c);
  WindowSampler sampler(data.train, c.train.sequence_length, c.train.batch_size, c.train.seed);
  if (c.train.place.weight > 0) sampler.PairPlaces(c.train.place);
  CheckBatchesFit(c, sampler);
  WindowSampler val_sampler(data.validation, c.train.sequence_length, c.train.batch_size, c.train.seed);
  const std::vector<Batch> val_batches = val_sampler.FixedBatches(c.train.val_windows);
  if (val_batches.empty()) throw ConfigError("validation flights shorter than train.sequence_length");

  StateSpaceModel model(c.model);
  if (!resume && !c.train.init.empty()) InitialiseWeights(c.train.init, c.model, model);
  int64_t parameters = 0;
  for (const auto& p : model->parameters()) parameters += p.numel();
  spdlog::info("model: {} parameters; estimated training memory {:.2f} GiB (train.memory_budget_gib {:g})", parameters,
               EstimateTrainingMemory(c).bytes() / (1024.0 * 1024.0 * 1024.0), c.train.memory_budget_gib);
  const auto& o = c.train.optimizer;
  torch::optim::Adam optimizer(model->parameters(),
                               torch::optim::AdamOptions(o.lr).betas({o.beta1, o.beta2}).amsgrad(o.amsgrad));
  // Every epoch has the same number of batches, so the progress is one count; the loop keeps it
  // from here on (loop.progress()).
  const Progress start =
      resume ? ResumeFrom(CheckpointPath(run_dir), run_dir, int64_t(sampler.batches()), model, optimizer) : Progress{};
  ApplyMemoryFormat(model, c.train.memory_format);
  std::vector<Json> kept = ReadMetrics(run_dir / "metrics.jsonl", resume ? start.step : -1);
  // Every input is known to be good: the run folder's config, then its metrics.
  if (world.writer()) config::WriteResolved(run_dir.string(), config::ToJson(c));
  MetricsLog metrics(run_dir / "metrics.jsonl", std::move(kept), world.writer(), resume ? start.step + 1 : 0);

  // The process group, once every input is known to be good.
  Communicator comm(world, timeout);
  if (world.distributed()) JoinRanks(c, world, start, metrics.rows().size(), model, comm);
  TrainingLoop loop(c, run_dir, {model, optimizer, sampler, val_batches, metrics, comm}, start);
  int64_t val_windows = 0;
  for (const auto& b : val_batches) val_windows += b.frames.size(0);
  spdlog::info("{} training windows ({} batches per epoch), {} validation windows; {} steps", sampler.windows(),
               loop.per_epoch(), val_windows, loop.total_steps());

  if (!resume) loop.Validate();  // the untrained model's, so a run shows how far it got
  while (!loop.finished() && !loop.StopEarly()) loop.RunEpoch();
  if (loop.progress().batch > 0) loop.Validate();  // stopped by train.max_steps inside an epoch
  if (loop.StopEarly()) {
    spdlog::info("early stop at epoch {}: validation free energy has not improved for {} epochs", loop.progress().epoch,
                 c.train.patience);
  }

  TrainSummary& summary = loop.summary();
  summary.frames_per_s =
      loop.step_seconds() > 0 ? double(summary.steps * loop.frames_per_step()) / loop.step_seconds() : 0;
  summary.data_wait_s = loop.wait_seconds();
  if (!world.writer()) {
    summary.seconds = Seconds(t_start, Clock::now());
    return summary;
  }
  // The end: model.pt and the pictures.
  summary.model = run_dir / "model.pt";
  ExportPosterior(model, ExportMetadata(c, loop.progress().step), summary.model);
  WriteLossCurves(run_dir / "loss.png", metrics.rows());
  WriteReconstructionSample(model, val_batches.front(), loop.sequence_options(), c, run_dir / "reconstructions.png");
  metrics.AddImage("reconstructions", run_dir / "reconstructions.png", loop.progress().step);
  summary.seconds = Seconds(t_start, Clock::now());
  return summary;
}

}  // namespace lslam::train
