#include "latentslam/train/train_config.h"

namespace lslam::train {

void CheckTrainConfig(const TrainConfig& c, const std::string& origin) {
  const ModelOptions& m = c.model;
  const size_t layers = m.encoder_channels.size();
  if (layers == 0) throw ConfigError(origin + ": model.encoder_channels: is empty (the encoder needs at least one layer)");
  if (layers >= 31 || (m.image_size % (1 << layers)) != 0) {
    throw ConfigError(origin + ": model.image_size: " + std::to_string(m.image_size) +
                      " is not divisible by 2^" + std::to_string(layers) + " (one halving per " +
                      "model.encoder_channels entry)");
  }
  if (m.decoder_channels.size() + 1 != layers) {
    throw ConfigError(origin + ": model.decoder_channels: has " +
                      std::to_string(m.decoder_channels.size()) + " entries; with " +
                      std::to_string(layers) + " encoder layers it needs " +
                      std::to_string(layers - 1));
  }
}

void CheckFlightActions(const FlightReader& flight, const ModelOptions& m) {
  const auto columns = flight.tracks().actions.cols();
  if (columns != m.action_size) {
    throw DataError(flight.path().string() + ": /action: has " + std::to_string(columns) +
                    " columns but model.action_size is " + std::to_string(m.action_size));
  }
}

TrainConfig LoadTrainConfig(const std::string& file, const std::vector<std::string>& sets) {
  const config::Document doc = config::LoadDocument(file, sets);
  TrainConfig c = config::Parse<TrainConfig>(doc);
  CheckTrainConfig(c, doc.origin.Where("model"));
  return c;
}

}  // namespace lslam::train
