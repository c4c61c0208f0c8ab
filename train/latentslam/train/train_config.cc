#include "latentslam/train/train_config.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <filesystem>
#include <functional>

#include "latentslam/util/utf8.h"

namespace lslam::train {

void CheckFields(const config::Reader& r, const ModelOptions& m) {
  // The three keys depend on each other: named with where the model's keys came from (a --set of
  // one of them, else the file).
  const auto fail = [&](const char* key, const std::string& problem) {
    throw ConfigError(r.origin().Where(r.path()) + ": " + r.Child(key) + ": " + problem);
  };
  const size_t layers = m.encoder_channels.size();
  if (layers == 0) fail("encoder_channels", "is empty (the encoder needs at least one layer)");
  if (layers >= 31 || (m.image_size % (1 << layers)) != 0) {
    fail("image_size", std::to_string(m.image_size) + " is not divisible by 2^" + std::to_string(layers) +
                           " (one halving per model.encoder_channels entry)");
  }
  if (m.decoder_channels.size() + 1 != layers) {
    fail("decoder_channels", "has " + std::to_string(m.decoder_channels.size()) + " entries; with " +
                                 std::to_string(layers) + " encoder layers it needs " + std::to_string(layers - 1));
  }
}

void CheckFields(const config::Reader& r, const TrainConfig& c) { CheckTrainingBudget(c, r.origin()); }

void CheckFlightActions(const FlightReader& flight, const ModelOptions& m) {
  const auto columns = flight.tracks().actions.cols();
  if (HasCommands(flight.tracks()) && columns != m.action_size) {
    throw DataError(flight.path().string() + ": /action: has " + std::to_string(columns) +
                    " columns but model.action_size is " + std::to_string(m.action_size));
  }
}

// The shapes of networks.h: the parameters exactly, the activations as a count of the values
// each layer produces per frame (NetworksTest checks the parameters against the real model).
TrainingMemory EstimateTrainingMemory(const TrainConfig& c) {
  const ModelOptions& m = c.model;
  const int64_t latent = m.latent_size, actions = m.action_size, hidden = m.prior_hidden, features = m.encoder_hidden;
  const int64_t side = int64_t(m.image_size) >> m.encoder_channels.size();  // after the encoder
  const int64_t last = m.encoder_channels.empty() ? 3 : m.encoder_channels.back();
  const auto conv = [](int64_t in, int64_t out) { return out * in * 9 + out; };
  const auto linear = [](int64_t in, int64_t out) { return out * in + out; };
  TrainingMemory t;
  // Prior: LSTM cell (two biases) and head; posterior: convs, features, head; likelihood:
  // projection, upsampling convs, the last conv to RGB.
  int64_t p = 4 * hidden * (latent + actions + hidden + 2) + linear(hidden, 2 * latent);
  double values = 3.0 * m.image_size * m.image_size;  // the frame
  int64_t in = 3, res = m.image_size;
  for (const int out : m.encoder_channels) {
    p += conv(in, out);
    res /= 2;
    values += 2.0 * double(out) * double(res * res);  // the conv and its leaky ReLU
    in = out;
  }
  p += linear(last * side * side, features) + linear(features + hidden + latent + actions, 2 * latent);
  p += linear(latent, last * side * side);
  values += 2.0 * double(features) + 8.0 * double(hidden) + 12.0 * double(latent) + 2.0 * double(last * side * side);
  in = last, res = side;
  for (const int out : m.decoder_channels) {
    p += conv(in, out);
    res *= 2;
    values += double(in + 2 * out) * double(res * res);  // upsampled, conv, leaky ReLU
    in = out;
  }
  p += conv(in, 3);
  values += double(in + 3 + 6) * double(m.image_size) * m.image_size;  // upsampled, RGB, the likelihood's terms
  t.parameters = p;
  t.activations_per_frame = values;
  t.parameter_bytes = 32.0 * double(p);
  t.activation_bytes = 8.0 * values * double(c.train.batch_size) * double(c.train.sequence_length);
  return t;
}

void CheckTrainingBudget(const TrainConfig& c, const config::Origin& origin) {
  const TrainingMemory t = EstimateTrainingMemory(c);
  constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;
  if (t.bytes() <= c.train.memory_budget_gib * kGiB) return;
  const bool activations = t.activation_bytes >= t.parameter_bytes;
  const std::vector<std::string> keys =
      activations ? std::vector<std::string>{"train.batch_size", "train.sequence_length", "model.image_size"}
                  : std::vector<std::string>{"model.latent_size", "model.encoder_hidden", "model.prior_hidden",
                                             "model.encoder_channels", "model.decoder_channels"};
  std::string where = origin.Where(keys.front()), names;
  for (const auto& k : keys) {
    if (origin.Where(k).rfind("--set", 0) == 0 && where.rfind("--set", 0) != 0) where = origin.Where(k);
    names += (names.empty() ? "" : ", ") + k;
  }
  throw ConfigError(fmt::format(
      "{}: {}: the training would need about {:.1f} GiB, above train.memory_budget_gib {:g} ({} parameters with "
      "their gradients, Adam's moments and the checkpoint: {:.2f} GiB; {} frames per step (train.batch_size {} x "
      "train.sequence_length {}) of {:.0f} values each: {:.2f} GiB); lower {}, or raise train.memory_budget_gib",
      where, names, t.bytes() / kGiB, c.train.memory_budget_gib, t.parameters, t.parameter_bytes / kGiB,
      int64_t(c.train.batch_size) * c.train.sequence_length, c.train.batch_size, c.train.sequence_length,
      t.activations_per_frame, t.activation_bytes / kGiB, names));
}

const std::vector<std::string>& ResumableKeys() {
  static const std::vector<std::string> keys = {
      "train.epochs",           "train.max_steps",         "train.patience",
      "train.checkpoint_every", "train.log_every",         "train.memory_format",
      "train.precision",        "train.memory_budget_gib", "data.stream"};
  return keys;
}

void CheckResumeChanges(const TrainConfig& run, const std::string& run_file, const TrainConfig& resumed,
                        const config::Origin& resumed_origin) {
  const auto& allowed = ResumableKeys();
  std::string list;
  for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
  // Objects are walked key by key; any other value (arrays included) is compared whole.
  const std::function<void(const nlohmann::json&, const nlohmann::json&, const std::string&)> walk =
      [&](const nlohmann::json& a, const nlohmann::json& b, const std::string& path) {
        if (a.is_object() && b.is_object()) {
          for (const auto& [key, value] : a.items()) {
            walk(value, b.contains(key) ? b.at(key) : nlohmann::json(), path.empty() ? key : path + "." + key);
          }
          return;
        }
        if (a == b || std::find(allowed.begin(), allowed.end(), path) != allowed.end()) return;
        throw ConfigError(resumed_origin.Where(path) + ": " + path + ": cannot change on --resume (" + run_file +
                          " has " + Printable(a.dump(), 60) + ", now " + Printable(b.dump(), 60) +
                          "); a resume may change only " + list + " (other settings: a new run with --out)");
      };
  walk(config::ToJson(run), config::ToJson(resumed), "");
}

TrainConfig LoadTrainConfig(const std::string& file, const std::vector<std::string>& sets, config::Origin* origin) {
  config::Document doc;
  TrainConfig c = config::Load<TrainConfig>(file, sets, &doc);
  if (!c.train.init.empty() && !std::filesystem::exists(c.train.init)) {
    throw ConfigError(doc.origin.Where("train.init") + ": train.init: " + c.train.init +
                      ": no such run folder or model file");
  }
  if (origin != nullptr) *origin = doc.origin;
  return c;
}

}  // namespace lslam::train
