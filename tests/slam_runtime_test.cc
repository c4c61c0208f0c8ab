#include "latentslam/slam/slam_runtime.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "flight_fixtures.h"
#include "lab_fixture.h"
#include "latentslam/io/flight.h"
#include "latentslam/slam/template_view_cells.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {

SlamRuntime TemplateRuntime(const SlamConfig& c) {
  return SlamRuntime(c, std::make_unique<TemplateViewCells>(c.view_cells.templates));
}

SlamConfig TemplateConfig() {
  SlamConfig c;
  c.view_cells.kind = ViewCellKind::kTemplate;
  return c;
}

// Every frame of the tiny lab flight through the runtime; returns the per-frame results.
std::vector<FrameResult> MapFlight(SlamRuntime& rt, const FlightReader& f) {
  std::vector<uint8_t> rgb(f.frame_bytes());
  std::vector<FrameResult> out;
  const FlightTracks& t = f.tracks();
  for (size_t i = 0; i < f.size(); ++i) {
    f.ReadFrames(i, 1, rgb.data());
    const FrameView view{rgb.data(), f.width(), f.height(), nullptr, 0};
    out.push_back(rt.Step(view, {t.odometry(int(i), 0), t.odometry(int(i), 1), t.odometry(int(i), 3)}));
  }
  return out;
}

TEST(SlamRuntimeTest, MapsARealFlightBridgingResetsAndClosingLoops) {
  const FlightReader f(testing::TinyLabFlight(testing::kTinyLabTwoLaps));
  SlamRuntime rt = TemplateRuntime(TemplateConfig());
  const auto results = MapFlight(rt, f);
  const int first_lap = results[300].experience.experience;  // experiences made in 30 s (21 m)
  int resets = 0, closures = 0, made = 0;
  for (const auto& r : results) {
    resets += r.odometry.reset;
    closures += r.experience.loop_closure;
    // A closure links back to the first lap: no short loop onto a place seen moments ago.
    if (r.experience.loop_closure) {
      EXPECT_LT(r.experience.experience, first_lap);
    }
    made += r.view.created;
    // A reset is bridged: the map never jumps back to the origin with the estimate.
    if (r.odometry.reset) {
      EXPECT_TRUE(r.odometry.bridged);
    }
  }
  EXPECT_GT(resets, 0) << "the tiny preset's odometry resets";
  EXPECT_GT(closures, 0) << "the second lap around row 2 comes back over the first";
  EXPECT_EQ(made, rt.view_cells().size());
  EXPECT_EQ(rt.pose_cells().view_cells(), rt.view_cells().size());
  EXPECT_GE(int(rt.experience_map().experiences().size()), rt.view_cells().size());
}

TEST(SlamRuntimeTest, SnapshotRestoresIntoAFreshRuntime) {
  const FlightReader f(testing::TinyLabFlight());
  SlamRuntime a = TemplateRuntime(TemplateConfig());
  MapFlight(a, f);
  const MapSnapshot s = a.Snapshot();
  ASSERT_EQ(s.view_cells(), a.view_cells().size());
  SlamRuntime b = TemplateRuntime(TemplateConfig());
  b.Restore(s);
  EXPECT_EQ(b.view_cells().size(), a.view_cells().size());
  EXPECT_EQ(b.experience_map().experiences().size(), a.experience_map().experiences().size());
  EXPECT_EQ(b.experience_map().links().size(), a.experience_map().links().size());
  const MapSnapshot t = b.Snapshot();
  EXPECT_EQ(t.descriptors, s.descriptors);
  // The restored map is found again: frames of the same flight match its cells.
  const auto again = MapFlight(b, f);
  int matched = 0;
  for (const auto& r : again) matched += !r.view.created;
  EXPECT_GT(matched, int(again.size()) / 2);
}

TEST(SlamRuntimeTest, RestoreRejectsAnotherKindNamingTheSource) {
  MapSnapshot s;
  s.source = "saved/map.json";
  s.kind = ViewCellKind::kLatent;
  SlamRuntime rt = TemplateRuntime(TemplateConfig());
  const std::string msg = testing::ErrorOf<DataError>([&] { rt.Restore(s); });
  EXPECT_NE(msg.find("saved/map.json: view_cells.kind: the map has latent view cells"), std::string::npos) << msg;
}

}  // namespace
}  // namespace lslam
