// Every shipped config under configs/<app>/ parses with its app's struct, and every number of
// every config has a finite range, so that an absurd value fails on reading naming its key.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>

#include "flight_fixtures.h"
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

struct Unbounded {
  int size = 1;
  double scale = 1;
  std::vector<double> weights;
  bool flag = false;
};
template <class V>
void VisitFields(V& v, Unbounded& o) {
  v("size", o.size, config::AtLeast(1));
  v("scale", o.scale, config::Between(0, 1));
  v("weights", o.weights);
  v("flag", o.flag);
}

TEST(ConfigBoundsTest, TheAuditFindsNumbersWithoutAFiniteRange) {
  EXPECT_EQ(config::UnboundedFields<Unbounded>(), (std::vector<std::string>{"size", "weights[]"}));
}

TEST(ConfigBoundsTest, EveryNumberOfEveryConfigIsBounded) {
  EXPECT_EQ(config::UnboundedFields<SlamConfig>(), std::vector<std::string>{});
  EXPECT_EQ(config::UnboundedFields<synth::SynthConfig>(), std::vector<std::string>{});
  EXPECT_EQ(config::UnboundedFields<train::TrainConfig>(), std::vector<std::string>{});
  EXPECT_EQ(config::UnboundedFields<EvalOptions>(), std::vector<std::string>{});
}

template <class Load>
std::string ErrorOf(const Load& load) {
  return testing::ErrorOf<ConfigError>(load);
}

TEST(ConfigBoundsTest, AbsurdSizesFailOnReadingNamingTheKey) {
  const auto slam = [](const std::string& set) { return ErrorOf([&] { config::Load<SlamConfig>("", {set}); }); };
  const auto synth = [](const std::string& set) {
    return ErrorOf([&] { config::Load<synth::SynthConfig>("", {set}); });
  };
  const auto train = [](const std::string& set) { return ErrorOf([&] { train::LoadTrainConfig("", {set}); }); };
  EXPECT_EQ(slam("pose_cells.dim_xy=1000000000"),
            "--set pose_cells.dim_xy=1000000000: pose_cells.dim_xy: 1e+09 is out of range [3, 256]");
  EXPECT_EQ(slam("pose_cells.dim_th=1e9"),
            "--set pose_cells.dim_th=1e9: pose_cells.dim_th: 1e+09 is out of range [3, 360]");
  EXPECT_EQ(slam("pose_cells.excite_kernel=100000"),
            "--set pose_cells.excite_kernel=100000: pose_cells.excite_kernel: 100000 is out of range [1, 63]");
  EXPECT_EQ(slam("view_cells.template_width=100000"),
            "--set view_cells.template_width=100000: view_cells.template_width: 100000 is out of range [1, 1024]");
  EXPECT_EQ(synth("scene.length=1e12"), "--set scene.length=1e12: scene.length: 1e+12 is out of range [2, 1000]");
  EXPECT_EQ(synth("scene.racks=[{\"bays\": 1000000000}]"),
            "--set scene.racks=[{\"bays\": 1000000000}]: scene.racks[0].bays: 1e+09 is out of range [1, 1000]");
  EXPECT_EQ(synth("seed=99999999999999999999"),
            "--set seed=99999999999999999999: seed: 1e+20 is out of range [0, 9.0072e+15]");
  EXPECT_EQ(train("model.latent_size=1000000"),
            "--set model.latent_size=1000000: model.latent_size: 1e+06 is out of range [1, 4096]");
}

TEST(ConfigBoundsTest, ValuesTheirLibrariesWouldRefuseAreConfigErrors) {
  // Adam needs beta1 < 1; a shift of half the template leaves nothing to compare.
  EXPECT_EQ(ErrorOf([] { train::LoadTrainConfig("", {"train.optimizer.beta1=1"}); }),
            "--set train.optimizer.beta1=1: train.optimizer.beta1: 1 is out of range [0, 0.99999]");
  EXPECT_EQ(ErrorOf([] { config::Load<SlamConfig>("", {"view_cells.shift_match=30"}); }),
            "--set view_cells.shift_match=30: view_cells.shift_match: 30 leaves no overlap: template_width (60) must "
            "exceed 2 * shift_match");
  EXPECT_EQ(ErrorOf([] { config::Load<SlamConfig>("", {"view_cells.shift_match=29"}); }), "");
  EXPECT_EQ(ErrorOf([] { train::LoadTrainConfig("", {"model.encoder_channels=[]"}); }),
            "--set model.encoder_channels=[]: model.encoder_channels: is empty (the encoder needs at least one layer)");
}

}  // namespace
}  // namespace lslam
