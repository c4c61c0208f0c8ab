#include "latentslam/train/train_config.h"

#include <gtest/gtest.h>

#include <fstream>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam::train {
namespace {

// The error of parsing `c` written out as run/config.json: its CheckFields run in every parse.
std::string CheckError(const TrainConfig& c) {
  config::Document doc;
  doc.json = config::ToJson(c);
  doc.origin.file = "run/config.json";
  try {
    config::Parse<TrainConfig>(doc);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TrainConfigTest, TheDefaultsAndTheShippedConfigsPass) {
  EXPECT_EQ(CheckError(TrainConfig{}), "(no error)");
  for (const char* name : {"default", "tiny", "lab-quick", "lab"}) {
    EXPECT_NO_THROW(LoadTrainConfig(std::string(LSLAM_SOURCE_DIR) + "/configs/train/" + name + ".json", {})) << name;
  }
}

TEST(TrainConfigTest, AnImageSizeThatDoesNotHalveThroughTheEncoderIsRejected) {
  TrainConfig c;
  c.model.image_size = 48;  // five stride-2 layers need a multiple of 32
  EXPECT_EQ(CheckError(c).rfind("run/config.json: model.image_size: 48 is not divisible by 2^5", 0), 0u)
      << CheckError(c);
  c.model.image_size = 96;
  EXPECT_EQ(CheckError(c), "(no error)");
  c.model.encoder_channels = {8, 16, 32, 64, 128, 256};  // six layers: 96 is not a multiple of 64
  c.model.decoder_channels = {128, 64, 32, 16, 8};
  EXPECT_EQ(CheckError(c).rfind("run/config.json: model.image_size: 96 is not divisible by 2^6", 0), 0u)
      << CheckError(c);
}

TEST(TrainConfigTest, TheDecoderNeedsOneStageFewerThanTheEncoder) {
  TrainConfig c;
  c.model.decoder_channels = {128, 64, 32};
  EXPECT_EQ(CheckError(c).rfind("run/config.json: model.decoder_channels: has 3 entries", 0), 0u) << CheckError(c);
}

// Every parse runs them, not only lslam-train's LoadTrainConfig: lslam-train export parses a
// checkpoint's config with config::Parse alone.
TEST(TrainConfigTest, EveryParseRunsTheCrossFieldChecks) {
  EXPECT_EQ(
      testing::ErrorOf<ConfigError>([] { config::Load<TrainConfig>("", {"model.decoder_channels=[8]"}); }),
      "--set model.decoder_channels=[8]: model.decoder_channels: has 1 entries; with 5 encoder layers it needs 4");
  const std::string budget =
      testing::ErrorOf<ConfigError>([] { config::Load<TrainConfig>("", {"train.memory_budget_gib=0.01"}); });
  EXPECT_NE(budget.find("above train.memory_budget_gib 0.01"), std::string::npos) << budget;
}

TEST(TrainConfigTest, PatienceParses) {
  const auto dir = testing::TestDir("train-config");
  const std::string file = (dir / "c.json").string();
  std::ofstream(file) << R"({"train": {"patience": 7, "epochs": 30}})";
  EXPECT_EQ(TrainConfig{}.train.patience, 0) << "off unless set";
  EXPECT_EQ(LoadTrainConfig(file, {}).train.patience, 7);
  EXPECT_EQ(LoadTrainConfig(file, {"train.patience=3"}).train.patience, 3);
  try {
    LoadTrainConfig(file, {"train.patience=-1"});
    FAIL() << "a negative patience";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("train.patience"), std::string::npos) << e.what();
  }
}

TEST(TrainConfigTest, FlightActionsMustMatchTheModel) {
  const auto dir = testing::TestDir("train-config-actions");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(4, 16, 16, false));
  const FlightReader flight(dir / "f.h5");
  ModelOptions m;
  EXPECT_NO_THROW(CheckFlightActions(flight, m));
  m.action_size = 3;
  try {
    CheckFlightActions(flight, m);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "f.h5").string() + ": /action: has 4 columns but model.action_size is 3");
  }
}

}  // namespace
}  // namespace lslam::train
