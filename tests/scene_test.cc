#include "latentslam/synth/scene.h"

#include <gtest/gtest.h>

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
  EXPECT_GT(s.boxes.size(), 500u);  // uprights, boards and hundreds of items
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

}  // namespace
}  // namespace lslam::synth
