#include "latentslam/synth/flight_generator.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "flight_fixtures.h"
#include "latentslam/io/flight.h"
#include "latentslam/util/config.h"

namespace lslam::synth {
namespace {
namespace fs = std::filesystem;

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(FlightGeneratorTest, WritesTheFlightWithGroundTruthAndPreviewsDeterministically) {
  const fs::path dir = testing::TestDir("generator");
  const auto doc = config::LoadDocument(PresetPath("tiny").string(), {"frames=80"});
  const SynthConfig c = config::Parse<SynthConfig>(doc);
  const Scene scene = BuildScene(c.scene, c.scene_seed);
  const FlightStats a = GenerateFlight(c, scene, dir / "a.h5", dir / "preview");
  const FlightStats b = GenerateFlight(c, scene, dir / "b.h5");
  EXPECT_EQ(a.frames, 80);
  EXPECT_GT(a.distance_m, 1.0);
  EXPECT_EQ(a.resets, b.resets);
  EXPECT_EQ(Bytes(dir / "a.h5"), Bytes(dir / "b.h5")) << "same config and seed, same bytes";
  EXPECT_TRUE(fs::exists(dir / "preview" / "contact_sheet.png"));
  EXPECT_TRUE(fs::exists(dir / "preview" / "route.png"));
  const FlightReader f(dir / "a.h5");
  EXPECT_EQ(f.size(), 80u);
  EXPECT_EQ(f.width(), c.camera.width);
  EXPECT_TRUE(f.tracks().has_groundtruth());
  // The flown distance is the ground truth's path length.
  double path = 0;
  const auto& gt = f.tracks().groundtruth;
  for (int i = 1; i < gt.rows(); ++i) path += std::hypot(gt(i, 0) - gt(i - 1, 0), gt(i, 1) - gt(i - 1, 1));
  EXPECT_NEAR(path, a.distance_m, 0.05 * a.distance_m);
}

}  // namespace
}  // namespace lslam::synth
