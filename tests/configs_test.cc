// Every shipped config under configs/<app>/ parses with its app's struct.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>

#include "latentslam/eval/eval_options.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/synth/synth_config.h"
#include "latentslam/train/train_config.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

TEST(ShippedConfigsTest, EveryConfigParses) {
  const std::map<std::string, std::function<void(const std::string&)>> parsers = {
      {"train", [](const std::string& f) { train::LoadTrainConfig(f, {}); }},
      {"run", [](const std::string& f) { config::Load<SlamConfig>(f); }},
      {"synth", [](const std::string& f) { config::Load<synth::SynthConfig>(f); }},
      {"eval", [](const std::string& f) { config::Load<EvalOptions>(f); }},
  };
  int parsed = 0;
  for (const auto& [app, parse] : parsers) {
    const fs::path dir = fs::path(LSLAM_SOURCE_DIR) / "configs" / app;
    ASSERT_TRUE(fs::is_directory(dir)) << dir;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().extension() != ".json") continue;
      EXPECT_NO_THROW(parse(entry.path().string())) << entry.path();
      ++parsed;
    }
  }
  EXPECT_GE(parsed, 4);
}

}  // namespace
}  // namespace lslam
