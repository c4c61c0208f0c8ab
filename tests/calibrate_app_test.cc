// lslam-train calibrate end to end: the shipped model's own descriptors on a real synthetic flight
// with revisits (two laps of the tiny lab loop) choose its view-cell threshold and uncertainty
// limit; the calibrated model.pt loads in lslam-run, which takes them where the config is silent.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>

#include "flight_fixtures.h"
#include "lab_fixture.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

// The resolved config lslam-run --check prints (stdout only).
nlohmann::json Resolved(const std::string& args) {
  const auto r = testing::RunCommand(App("run") + " --check --log-level off " + args + " 2>/dev/null");
  EXPECT_EQ(r.status, 0) << r.output;
  return nlohmann::json::parse(r.output);
}

TEST(CalibrateAppTest, TheModelCarriesItsThresholdsAndLslamRunUsesThem) {
  const fs::path dir = testing::TestDir("calibrate-app");
  const fs::path flight = testing::TinyLabFlight(testing::kTinyLabTwoLaps);
  const std::string shipped = std::string(LSLAM_SOURCE_DIR) + "/data/models/lab/model.pt";
  const fs::path calibrated = dir / "calibrated.pt";
  const auto check = testing::RunCommand(App("train") + " calibrate --model " + shipped + " --flights " +
                                         flight.string() + " --out " + calibrated.string() + " --check 2>&1");
  ASSERT_EQ(check.status, 0) << check.output;
  EXPECT_FALSE(fs::exists(calibrated)) << "--check writes nothing";
  const auto r = testing::RunCommand(App("train") + " calibrate --model " + shipped + " --flights " + flight.string() +
                                     " --out " + calibrated.string() + " 2>&1");
  ASSERT_EQ(r.status, 0) << r.output;
  // "latent_threshold T (precision P, recall R of N revisits), latent_max_uncertainty U"
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      r.output, m,
      std::regex(R"(latent_threshold ([0-9.]+) .* of ([0-9]+) revisits\), latent_max_uncertainty ([0-9.]+))")))
      << r.output;
  const double threshold = std::stod(m[1]), limit = std::stod(m[3]);
  EXPECT_GT(std::stoi(m[2]), 0) << "the second lap revisits the first";
  EXPECT_GT(threshold, 0);
  EXPECT_LE(threshold, 2);
  EXPECT_GT(limit, 0);

  const std::string run = "--view-cells latent --flight " + flight.string() + " --model ";
  const auto defaults = Resolved(run + shipped)["view_cells"];
  const auto own = Resolved(run + calibrated.string())["view_cells"];
  EXPECT_NEAR(own["latent_threshold"].get<double>(), threshold, 5e-5) << "printed to 4 decimals";
  EXPECT_NEAR(own["latent_max_uncertainty"].get<double>(), limit, 5e-5);
  EXPECT_NE(own["latent_threshold"], defaults["latent_threshold"]) << "the shipped model's own calibration is another";
  // The config's own value wins, key by key.
  const auto set = Resolved(run + calibrated.string() + " --set view_cells.latent_threshold=0.3")["view_cells"];
  EXPECT_EQ(set["latent_threshold"].get<double>(), 0.3);
  EXPECT_NEAR(set["latent_max_uncertainty"].get<double>(), limit, 5e-5);
  // And it maps: the calibrated archive is a real model for the runtime.
  const auto mapped = testing::RunCommand(App("run") + " --log-level warn " + run + calibrated.string() +
                                          " --max-frames 50 --out " + (dir / "map").string());
  EXPECT_EQ(mapped.status, 0) << mapped.output;
}

// Values chosen elsewhere (tools/experiments/tune.sh) are written as given, and the flights
// measure them; a given value and the rule's parameter for it cannot both be set.
TEST(CalibrateAppTest, GivenValuesAreWrittenAsGiven) {
  const fs::path dir = testing::TestDir("calibrate-app-given");
  const fs::path flight = testing::TinyLabFlight(testing::kTinyLabTwoLaps);
  const std::string calibrate = App("train") + " calibrate --model " + std::string(LSLAM_SOURCE_DIR) +
                                "/data/models/lab/model.pt --flights " + flight.string() + " --out ";
  const auto r =
      testing::RunCommand(calibrate + (dir / "given.pt").string() + " --threshold 0.0625 --max-uncertainty 0.25 2>&1");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("latent_threshold 0.0625 (precision"), std::string::npos) << r.output;
  const auto own = Resolved("--view-cells latent --flight " + flight.string() + " --model " +
                            (dir / "given.pt").string())["view_cells"];
  EXPECT_EQ(own["latent_threshold"].get<double>(), 0.0625);
  EXPECT_EQ(own["latent_max_uncertainty"].get<double>(), 0.25);

  const auto both =
      testing::RunCommand(calibrate + (dir / "both.pt").string() + " --threshold 0.0625 --precision 0.9 2>&1");
  EXPECT_NE(both.status, 0);
  EXPECT_NE(both.output.find("excludes"), std::string::npos) << both.output;
  EXPECT_FALSE(fs::exists(dir / "both.pt"));
}

// No ground truth with a revisit: there is nothing to choose the threshold on (exit 3, one line,
// no model written).
TEST(CalibrateAppTest, AFlightWithoutRevisitsCannotChooseTheThreshold) {
  const fs::path dir = testing::TestDir("calibrate-app-short");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(6, 48, 64, true));
  const auto r = testing::RunCommand(App("train") + " calibrate --model " + std::string(LSLAM_SOURCE_DIR) +
                                     "/data/models/lab/model.pt --flights " + (dir / "f.h5").string() + " --out " +
                                     (dir / "m.pt").string() + " --log-level error 2>&1");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("calibration: no frame with ground truth has an earlier view"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "m.pt"));
}

}  // namespace
}  // namespace lslam
