#include "latentslam/synth/scene.h"

#include <gtest/gtest.h>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam::synth {
namespace {

TEST(SceneTest, TheLabHasItsParts) {
  const LayoutOptions lab;
  const Scene s = BuildScene(lab, 7);
  EXPECT_FLOAT_EQ(s.hall.x(), 10.0f);
  EXPECT_FLOAT_EQ(s.hall.y(), 30.0f);
  ASSERT_EQ(s.rack_footprints.size(), 3u);
  // Three rows 0.8 m deep, 13.5 m long, aisles of 1.8 m between them.
  EXPECT_NEAR(s.rack_footprints[1].min.x() - s.rack_footprints[0].max.x(), 1.8f, 1e-5f);
  EXPECT_NEAR(s.rack_footprints[0].max.y() - s.rack_footprints[0].min.y(), 13.5f, 1e-5f);
  EXPECT_GT(s.boxes.size(), 500u);       // uprights, boards and hundreds of items
  EXPECT_GE(s.lights.size(), 4u * 10u);  // four lanes of strip lights
  for (const Box& b : s.boxes) {
    EXPECT_TRUE((b.min.array() >= -1e-5f).all() && (b.max.array() <= s.hall.array() + 1e-5f).all());
  }
}

TEST(SceneTest, SameSeedSameSceneOtherSeedOtherShelves) {
  const LayoutOptions lab;
  const Scene a = BuildScene(lab, 7), b = BuildScene(lab, 7), c = BuildScene(lab, 8);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (size_t i = 0; i < a.boxes.size(); ++i) {
    ASSERT_EQ(a.boxes[i].min, b.boxes[i].min);
    ASSERT_EQ(a.boxes[i].color, b.boxes[i].color);
  }
  bool differs = a.boxes.size() != c.boxes.size();
  for (size_t i = 0; !differs && i < a.boxes.size(); ++i) differs = a.boxes[i].min != c.boxes[i].min;
  EXPECT_TRUE(differs);
}

TEST(SceneTest, BadLayoutsNameTheRack) {
  LayoutOptions l;
  l.racks[2].x = 9.5;  // 9.5 + 0.8 > 10
  try {
    CheckLayout(l, "lab.json");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("lab.json: scene.racks[2]: rack [9.5, 10.3]"), std::string::npos) << e.what();
  }
  l = LayoutOptions{};
  l.racks[1].x = 3.0;  // on top of rack 0
  EXPECT_THROW(CheckLayout(l, "x"), ConfigError);
}

// The bound is computed from the layout alone; it must hold for any seed and fill, and stay
// within a small factor of what is built (else the budget refuses real scenes).
TEST(SceneTest, TheSizeBoundHoldsForAnySeed) {
  LayoutOptions l;
  l.racks.push_back({0.5, 14.3, 13.5, 0.8, 3.5, 40, 12});  // narrow bays, many levels
  l.open_area.desks = 40;
  for (const double fill : {0.85, 1.0}) {
    l.shelf_fill = fill;
    const SceneSize bound = BoundSceneSize(l);
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      const Scene s = BuildScene(l, seed);
      EXPECT_LE(double(s.boxes.size()), bound.boxes) << "seed " << seed << ", fill " << fill;
      EXPECT_GT(double(s.boxes.size()), bound.boxes / 6) << "seed " << seed << ", fill " << fill;
      EXPECT_LE(double(s.lights.size()), bound.lights);
    }
  }
  const SceneSize lab = BoundSceneSize(LayoutOptions{});
  EXPECT_LT(lab.boxes, 4000);
  EXPECT_LT(lab.lights, 70);
}

// Issue 25: 2,000 racks of 1,000 bays and 12 levels, every key in range, took 35 s and 3.6 GB
// before the first frame. The layout's bound is refused first, naming the keys and the budget.
TEST(SceneTest, AHallOverTheBudgetIsRefusedBeforeItIsBuilt) {
  LayoutOptions l;
  l.width = l.length = 1000;
  l.open_area.y_max = 0.4;
  l.racks.clear();
  for (int i = 0; i < 2000; ++i) l.racks.push_back({0.1 + 0.5 * i, 0.5, 999, 0.2, 2.0, 1000, 12});
  EXPECT_EQ(testing::ErrorOf<ConfigError>([&] { CheckLayout(l, "big.json"); }),
            "big.json: scene.racks (their number, length, bays and levels), scene.open_area: up to "
            "340028040 boxes (2000 racks), more than the scene's budget of 1000000 boxes");
  l = LayoutOptions{};
  l.length = 1000;
  l.light_spacing = 0.2;
  EXPECT_EQ(testing::ErrorOf<ConfigError>([&] { CheckLayout(l, "lit.json"); }),
            "lit.json: scene.racks (their number), scene.length, scene.light_spacing: up to 19956 "
            "lights (3 racks), more than the scene's budget of 2000 lights");
}

}  // namespace
}  // namespace lslam::synth
