#include "latentslam/util/config.h"

#include <gtest/gtest.h>

#include <fstream>

#include "flight_fixtures.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/train/train_config.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

std::string WriteConfig(const std::string& name, const std::string& text) {
  const fs::path path = testing::TestDir("config-" + name) / "c.json";
  std::ofstream(path) << text;
  return path.string();
}

// Returns the ConfigError message, or "" when loading succeeded.
template <class T>
std::string ErrorOf(const std::string& file, const std::vector<std::string>& sets = {}) {
  try {
    config::Load<T>(file, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigTest, MissingKeysKeepDefaults) {
  const auto c =
      config::Load<train::TrainConfig>(WriteConfig("defaults", R"({"train": {"optimizer": {"lr": 0.001}}})"));
  EXPECT_DOUBLE_EQ(c.train.optimizer.lr, 0.001);
  EXPECT_EQ(c.train.batch_size, 32);
  EXPECT_EQ(c.model.latent_size, 32);
  EXPECT_EQ(c.model.encoder_channels, (std::vector<int>{16, 32, 64, 128, 256}));
}

TEST(ConfigTest, WrongTypeNamesFileAndKeyPath) {
  const std::string file = WriteConfig("type", R"({"train": {"optimizer": {"lr": "fast"}}})");
  EXPECT_EQ(ErrorOf<train::TrainConfig>(file), file + ": train.optimizer.lr: expected number, got string");
}

TEST(ConfigTest, UnknownKeyIsAnError) {
  const std::string file = WriteConfig("unknown", R"({"pose_cells": {"dim_xyz": 21}})");
  const std::string msg = ErrorOf<SlamConfig>(file);
  EXPECT_EQ(msg.rfind(file + ": pose_cells.dim_xyz: unknown key", 0), 0u) << msg;
  EXPECT_NE(msg.find("dim_xy"), std::string::npos) << "should list the known keys: " << msg;
}

TEST(ConfigTest, IntegersRangesAndChoicesAreChecked) {
  EXPECT_NE(ErrorOf<SlamConfig>(WriteConfig("int2", R"({"pose_cells": {"dim_xy": 2.5}})"))
                .find("pose_cells.dim_xy: expected integer, got 2.5"),
            std::string::npos);
  EXPECT_NE(ErrorOf<SlamConfig>(WriteConfig("range", R"({"pose_cells": {"dim_xy": 1}})"))
                .find("pose_cells.dim_xy: 1 is out of range [3, 256]"),
            std::string::npos);
  EXPECT_NE(ErrorOf<SlamConfig>(WriteConfig("choice", R"({"view_cells": {"kind": "sift"}})"))
                .find("view_cells.kind: expected one of latent, template, got \"sift\""),
            std::string::npos);
  EXPECT_NE(ErrorOf<train::TrainConfig>(WriteConfig("array", R"({"model": {"encoder_channels": [16, "x"]}})"))
                .find("model.encoder_channels[1]: expected integer, got string"),
            std::string::npos);
  EXPECT_NE(ErrorOf<SlamConfig>(WriteConfig("object", R"({"pose_cells": 3})"))
                .find("pose_cells: expected object, got number"),
            std::string::npos);
}

TEST(ConfigTest, InvalidJsonNamesTheFile) {
  const std::string file = WriteConfig("json", "{\"pose_cells\": {\"dim_xy\": 21,}}");
  const std::string msg = ErrorOf<SlamConfig>(file);
  EXPECT_EQ(msg.rfind(file + ": not valid JSON", 0), 0u) << msg;
  EXPECT_EQ(ErrorOf<SlamConfig>("/nonexistent/c.json"), "/nonexistent/c.json: cannot open config file");
  EXPECT_NE(ErrorOf<SlamConfig>(WriteConfig("top", "[1, 2]")).find("expected a JSON object"), std::string::npos);
  // A file of the wrong shape is the file's fault, not the override's.
  const std::string array = WriteConfig("top-set", "[1, 2]");
  EXPECT_EQ(ErrorOf<SlamConfig>(array, {"pose_cells.dim_xy=21"}),
            array + ": expected a JSON object at the top level, got array");
  // A number JSON cannot hold is a JSON error of the file.
  const std::string huge = WriteConfig("huge", R"({"pose_cells": {"cell_size_m": 1e400}})");
  EXPECT_EQ(ErrorOf<SlamConfig>(huge).rfind(huge + ": not valid JSON: number overflow", 0), 0u)
      << ErrorOf<SlamConfig>(huge);
}

TEST(ConfigTest, SetOverridesFileValues) {
  const std::string file = WriteConfig("set", R"({"train": {"batch_size": 8}})");
  const auto c = config::Load<train::TrainConfig>(
      file, {"train.batch_size=16", "train.optimizer.lr=3e-4", "model.encoder_channels=[8,16]",
             "model.decoder_channels=[8]", "train.optimizer.amsgrad=true"});
  EXPECT_EQ(c.train.batch_size, 16);
  EXPECT_DOUBLE_EQ(c.train.optimizer.lr, 3e-4);
  EXPECT_EQ(c.model.encoder_channels, (std::vector<int>{8, 16}));
  EXPECT_TRUE(c.train.optimizer.amsgrad);
  const auto r = config::Load<SlamConfig>("", {"view_cells.kind=template"});  // bare word: string
  EXPECT_EQ(r.view_cells.kind, ViewCellKind::kTemplate);
}

TEST(ConfigTest, BadSetNamesTheOverride) {
  EXPECT_EQ(ErrorOf<train::TrainConfig>("", {"train.optimizer.lr=fast"}),
            "--set train.optimizer.lr=fast: train.optimizer.lr: expected number, got string");
  EXPECT_EQ(ErrorOf<SlamConfig>("", {"pose_cells.dim_xyz=3"})
                .rfind("--set pose_cells.dim_xyz=3: pose_cells.dim_xyz: unknown key", 0),
            0u);
  EXPECT_EQ(
      ErrorOf<SlamConfig>("", {"posecells.dim_xy=3"}).rfind("--set posecells.dim_xy=3: posecells: unknown key", 0), 0u);
  EXPECT_EQ(ErrorOf<SlamConfig>("", {"pose_cells"}), "--set pose_cells: expected key.path=value");
  EXPECT_EQ(ErrorOf<SlamConfig>("", {"pose_cells.dim_xy.deeper=3"}),
            "--set pose_cells.dim_xy.deeper=3: pose_cells.dim_xy: expected integer, got object");
}

// Issue 25: a --set argument was echoed raw, a newline or invalid UTF-8 and all. It is quoted
// printably in every message, and one that is not UTF-8 is refused (config.json holds UTF-8).
TEST(ConfigTest, SetArgumentsAreQuotedPrintablyAndMustBeUtf8) {
  EXPECT_EQ(ErrorOf<SlamConfig>("", {"pose_cells.dim_xy\n=3"})
                .rfind("--set pose_cells.dim_xy?=3: pose_cells.dim_xy?: unknown key", 0),
            0u);
  EXPECT_EQ(ErrorOf<SlamConfig>("", {"pose_cells.dim_xy=3\x1b[2J"}),
            "--set pose_cells.dim_xy=3?[2J: pose_cells.dim_xy: expected integer, got string");
  EXPECT_EQ(ErrorOf<SlamConfig>("", {"view_cells.kind=\xff\xfe"}), "--set view_cells.kind=??: not valid UTF-8");
  EXPECT_EQ(ErrorOf<SlamConfig>("", {"pose\ncells"}), "--set pose?cells: expected key.path=value");
  EXPECT_EQ(ErrorOf<SlamConfig>("", {"pose_cells..x=1"}), "--set pose_cells..x=1: empty key in path \"pose_cells..x\"");
  // Valid UTF-8 is taken (and quoted as '?' bytes where the message shows it).
  EXPECT_EQ(ErrorOf<SlamConfig>("", {"view_cells.kind=v\xc3\xa9"}),
            "--set view_cells.kind=v??: view_cells.kind: expected one of latent, template, got \"v??\"");
}

TEST(ConfigTest, ResolvedConfigRoundTrips) {
  auto c = config::Load<train::TrainConfig>("", {"train.batch_size=7", "model.latent_size=16"});
  const config::Json j = config::ToJson(c);
  EXPECT_EQ(j["train"]["batch_size"], 7);
  EXPECT_EQ(j["train"]["optimizer"]["lr"], 1e-4);
  EXPECT_EQ(j["model"]["encoder_channels"].size(), 5u);
  const std::string file = WriteConfig("roundtrip", j.dump());
  const auto again = config::Load<train::TrainConfig>(file);
  EXPECT_EQ(config::ToJson(again), j);
}

TEST(ConfigTest, CrossFieldCheckNamesTheKey) {
  try {
    train::LoadTrainConfig("", {"model.image_size=48"});
    FAIL() << "48 does not halve five times";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--set model.image_size=48: model.image_size: 48 is not divisible", 0), 0u)
        << e.what();
  }
}

TEST(ConfigTest, WriteResolvedWritesConfigJson) {
  const fs::path dir = testing::TestDir("config-write") / "run";
  config::WriteResolved(dir.string(), config::ToJson(SlamConfig{}));
  std::ifstream in(dir / "config.json");
  const auto j = config::Json::parse(in);
  EXPECT_EQ(j["pose_cells"]["dim_th"], 36);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1)
      << "only config.json, no temporary left";
}

}  // namespace
}  // namespace lslam
