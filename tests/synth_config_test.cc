#include "latentslam/synth/synth_config.h"

#include <gtest/gtest.h>

#include <set>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam::synth {
namespace {

std::string CheckError(const SynthConfig& c) {
  try {
    CheckSynthConfig(c, BuildScene(c.scene, c.scene_seed), "cfg.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

SynthConfig WithRoute(std::vector<std::vector<double>> waypoints) {
  SynthConfig c;
  c.route.waypoints = std::move(waypoints);
  return c;
}

TEST(SynthConfigTest, EveryParseChecksTheLayout) {  // scene.h's CheckFields: lslam-synth --check runs it
  const std::string e =
      testing::ErrorOf<ConfigError>([] { config::Load<SynthConfig>("", {"scene.open_area.y_max=90"}); });
  EXPECT_EQ(e, "--set scene.open_area.y_max=90: scene.open_area.y_max: beyond the hall's length");
}

TEST(SynthConfigTest, EveryPresetIsValidAndTheTestRouteIsNotATrainingRoute) {
  const auto names = PresetNames();
  for (const std::string want : {"lab-test", "tiny", "lab-train-1", "lab-train-7", "lab-tune-1", "lab-tune-drift-2",
                                 "lab-eval-1", "lab-eval-drift"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  }
  std::set<std::vector<std::vector<double>>> routes;
  std::set<unsigned long long> scenes;
  int lab_frames = 0;
  for (const auto& n : names) {
    const SynthConfig c = config::Load<SynthConfig>(PresetPath(n).string());
    EXPECT_EQ(CheckError(c), "") << n;
    EXPECT_EQ(c.camera_effects.enabled, n.rfind("lab-train-dr-", 0) == 0)
        << n << ": randomised only in the -dr- presets";
    if (n.rfind("lab-train-dr-", 0) == 0) {
      // lab-train-dr-N is lab-train-N with its camera randomised, nothing else.
      SynthConfig base = config::Load<SynthConfig>(PresetPath("lab-train-" + n.substr(13)).string());
      base.camera_effects.enabled = true;
      EXPECT_EQ(config::ToJson(c), config::ToJson(base)) << n;
      continue;
    }
    EXPECT_TRUE(routes.insert(c.route.waypoints).second) << n << " repeats another preset's route";
    // Presets share the lab, except evaluation and tuning flights through shelves re-stocked each
    // its own way.
    const bool restocked = n == "lab-eval-3" || n == "lab-eval-4" || n == "lab-eval-6" || n == "lab-eval-8" ||
                           n == "lab-tune-2" || n == "lab-tune-4";
    if (restocked) {
      EXPECT_NE(c.scene_seed, SynthConfig{}.scene_seed) << n << ": flies through re-stocked shelves";
      EXPECT_TRUE(scenes.insert(c.scene_seed).second) << n << " shares its re-stocked shelves";
    } else {
      EXPECT_EQ(c.scene_seed, SynthConfig{}.scene_seed) << n << ": presets share the lab";
    }
    if (n.rfind("lab-train-", 0) == 0) lab_frames += c.frames;
  }
  EXPECT_EQ(lab_frames, 7000);  // like the paper's ~7,500 training frames
}

TEST(SynthConfigTest, RouteOutsideTheHall) {
  EXPECT_EQ(CheckError(WithRoute({{4.5, 13.5}, {4.5, 31.0}})),
            "cfg.json: route.waypoints[1]: (4.5, 31) is outside the 10 x 30 m hall (or within 0.3 m of a wall)");
}

TEST(SynthConfigTest, RouteThroughARack) {
  const std::string e = CheckError(WithRoute({{1.4, 20.0}, {4.5, 20.0}}));
  EXPECT_NE(e.find("cfg.json: route.waypoints[0]: the leg (1.4, 20) -> (4.5, 20) passes through an obstacle"),
            std::string::npos)
      << e;
}

TEST(SynthConfigTest, MalformedRoutes) {
  EXPECT_NE(CheckError(WithRoute({{4.5, 13.5}})).find("route.waypoints: needs at least two"), std::string::npos);
  EXPECT_NE(CheckError(WithRoute({{4.5, 13.5}, {4.5}})).find("route.waypoints[1]: expected [x, y], got 1 numbers"),
            std::string::npos);
  SynthConfig c = WithRoute({{4.5, 13.5}, {4.5, 28.0}});
  c.route.height_max = 3.5;
  EXPECT_NE(CheckError(c).find("route.height_max: too close to the ceiling"), std::string::npos);
}

// Each leg is checked against every box of the scene: 20,000 waypoints in a scene within its
// budget took 12 s before the first frame.
TEST(SynthConfigTest, ARouteOverItsBudgetIsRefused) {
  std::vector<std::vector<double>> zigzag;
  for (int i = 0; i < 1001; ++i) zigzag.push_back({4.5, i % 2 == 0 ? 13.5 : 28.0});
  EXPECT_EQ(CheckError(WithRoute(zigzag)),
            "cfg.json: route.waypoints: 1001 waypoints, more than the route's budget of 1000");
  zigzag.pop_back();
  EXPECT_EQ(CheckError(WithRoute(zigzag)), "");
}

TEST(SynthConfigTest, ZeroFramesAndUnknownPreset) {
  try {
    config::Load<SynthConfig>("", {"frames=0"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "--set frames=0: frames: 0 is out of range [1, 1e+07]");
  }
  try {
    PresetPath("lab-tset");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--preset lab-tset: unknown preset (known: lab-eval-1, lab-eval-2, "),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace lslam::synth

namespace lslam::synth {
namespace {

TEST(SynthConfigTest, ACameraEffectsRangeMustNotBeUpsideDown) {
  SynthConfig c = config::Load<SynthConfig>(PresetPath("lab-train-dr-1").string());
  c.camera_effects.gain_min = 2, c.camera_effects.gain_max = 1;
  EXPECT_EQ(CheckError(c), "cfg.json: camera_effects.gain_min: must be at most its _max");
  c.camera_effects.gain_min = 1, c.camera_effects.hfov_min_deg = 100;
  EXPECT_EQ(CheckError(c), "cfg.json: camera_effects.hfov_min_deg: must be at most its _max");
}

}  // namespace
}  // namespace lslam::synth
