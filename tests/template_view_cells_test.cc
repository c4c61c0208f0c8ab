#include "latentslam/slam/template_view_cells.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace lslam {
namespace {

constexpr int kW = 120;  // 2 pixels per template column at the default width 60
constexpr int kH = 40;

// A random scene of grey and coloured blocks (4 x 8 pixels), RGB.
std::vector<std::uint8_t> Scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> level(0, 255);
  std::vector<std::uint8_t> img(static_cast<size_t>(kW) * kH * 3);
  for (int by = 0; by < kH; by += 8) {
    for (int bx = 0; bx < kW; bx += 4) {
      const int r = level(rng), g = level(rng), b = level(rng);
      for (int y = by; y < by + 8; ++y) {
        for (int x = bx; x < bx + 4; ++x) {
          std::uint8_t* p = &img[(static_cast<size_t>(y) * kW + x) * 3];
          p[0] = static_cast<std::uint8_t>(r);
          p[1] = static_cast<std::uint8_t>(g);
          p[2] = static_cast<std::uint8_t>(b);
        }
      }
    }
  }
  return img;
}

// The scene turned: every row rolled right by `px` pixels.
std::vector<std::uint8_t> Rolled(const std::vector<std::uint8_t>& img, int px) {
  std::vector<std::uint8_t> out(img.size());
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const int from = ((x - px) % kW + kW) % kW;
      for (int c = 0; c < 3; ++c) {
        out[(static_cast<size_t>(y) * kW + x) * 3 + c] = img[(static_cast<size_t>(y) * kW + from) * 3 + c];
      }
    }
  }
  return out;
}

TEST(TemplateViewCellsTest, FirstFrameMakesCellZero) {
  TemplateViewCells cells(TemplateViewCellOptions{});
  const auto img = Scene(1);
  const ViewCellMatch m = cells.Observe(img.data(), kW, kH);
  EXPECT_EQ(m.cell, 0);
  EXPECT_TRUE(m.created);
  EXPECT_EQ(m.best_cell, -1);
  EXPECT_TRUE(std::isinf(m.best_distance));
  EXPECT_EQ(cells.size(), 1);
  // The template is the downsampled, [0, 1] profile: 60 x 10.
  ASSERT_EQ(cells.profile().size(), 600u);
  for (float v : cells.profile()) {
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f);
  }
}

TEST(TemplateViewCellsTest, SameImageMatches) {
  TemplateViewCells cells(TemplateViewCellOptions{});
  const auto img = Scene(1);
  cells.Observe(img.data(), kW, kH);
  const ViewCellMatch m = cells.Observe(img.data(), kW, kH);
  EXPECT_EQ(m.cell, 0);
  EXPECT_FALSE(m.created);
  EXPECT_EQ(m.best_cell, 0);
  EXPECT_NEAR(m.best_distance, 0.0, 1e-7);
  EXPECT_EQ(cells.size(), 1);
}

TEST(TemplateViewCellsTest, ShiftedCopyMatchesWithinTheShiftRange) {
  TemplateViewCells cells(TemplateViewCellOptions{});
  const auto img = Scene(1);
  cells.Observe(img.data(), kW, kH);
  // 20 px = 10 template columns, a multiple of step_match 5, within shift_match 25.
  for (int px : {20, -20, 40, -50}) {
    const auto turned = Rolled(img, px);
    const ViewCellMatch m = cells.Observe(turned.data(), kW, kH);
    EXPECT_EQ(m.cell, 0) << px;
    EXPECT_FALSE(m.created) << px;
    EXPECT_NEAR(m.best_distance, 0.0, 1e-6) << px;
  }
  // 24 px = 12 columns: 2 columns off the shift grid; the blocks are 2 columns wide, so the
  // nearest shift still lines up half of them and the match is clearly worse, but no cell is
  // claimed wrongly: the best cell is still 0.
  const auto off_grid = Rolled(img, 24);
  const ViewCellMatch m = cells.Observe(off_grid.data(), kW, kH);
  EXPECT_EQ(m.best_cell, 0);
  EXPECT_GT(m.best_distance, 0.01);
}

TEST(TemplateViewCellsTest, ShiftBeyondTheRangeOrADifferentSceneMakesANewCell) {
  TemplateViewCells cells(TemplateViewCellOptions{});
  const auto a = Scene(1);
  cells.Observe(a.data(), kW, kH);
  const auto b = Scene(2);
  const ViewCellMatch m = cells.Observe(b.data(), kW, kH);
  EXPECT_TRUE(m.created);
  EXPECT_EQ(m.cell, 1);
  EXPECT_EQ(m.best_cell, 0);  // reported even though a new cell was made
  EXPECT_GT(m.best_distance, 0.03);
  EXPECT_LT(m.best_distance, 1.0);
  // Scene 2 again matches its own cell, not scene 1's.
  const ViewCellMatch again = cells.Observe(b.data(), kW, kH);
  EXPECT_EQ(again.cell, 1);
  EXPECT_FALSE(again.created);
  // Turned by 30 columns (60 px), more than shift_match: new.
  const auto far = Rolled(a, 60);
  EXPECT_TRUE(cells.Observe(far.data(), kW, kH).created);
  EXPECT_EQ(cells.size(), 3);
}

TEST(TemplateViewCellsTest, NoisyOrLargerCopyMatches) {
  TemplateViewCells cells(TemplateViewCellOptions{});
  const auto img = Scene(3);
  cells.Observe(img.data(), kW, kH);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> noise(-6, 6);
  std::vector<std::uint8_t> noisy(img.size());
  for (size_t i = 0; i < img.size(); ++i) {
    noisy[i] = static_cast<std::uint8_t>(std::clamp(img[i] + noise(rng), 0, 255));
  }
  const ViewCellMatch m = cells.Observe(noisy.data(), kW, kH);
  EXPECT_EQ(m.cell, 0);
  EXPECT_LT(m.best_distance, 0.01);
  // The same scene at twice the resolution gives the same template.
  std::vector<std::uint8_t> big(img.size() * 4);
  for (int y = 0; y < 2 * kH; ++y) {
    for (int x = 0; x < 2 * kW; ++x) {
      for (int c = 0; c < 3; ++c) {
        big[(static_cast<size_t>(y) * 2 * kW + x) * 3 + c] = img[(static_cast<size_t>(y / 2) * kW + x / 2) * 3 + c];
      }
    }
  }
  const ViewCellMatch b = cells.Observe(big.data(), 2 * kW, 2 * kH);
  EXPECT_EQ(b.cell, 0);
  EXPECT_NEAR(b.best_distance, 0.0, 1e-6);
}

TEST(TemplateViewCellsTest, NormalisationEvensOutExposure) {
  TemplateViewCellOptions o;
  o.normalisation = 0.4;
  TemplateViewCells cells(o);
  const auto img = Scene(4);
  cells.Observe(img.data(), kW, kH);
  auto dark = img;
  for (auto& v : dark) v = static_cast<std::uint8_t>(v * 0.6);
  EXPECT_EQ(cells.Observe(dark.data(), kW, kH).cell, 0);
  TemplateViewCells plain(TemplateViewCellOptions{});
  plain.Observe(img.data(), kW, kH);
  EXPECT_TRUE(plain.Observe(dark.data(), kW, kH).created);
}

TEST(TemplateViewCellsTest, ShiftLeavingNoColumnsIsRejected) {
  TemplateViewCellOptions o;
  o.width = 50;
  EXPECT_THROW(TemplateViewCells{o}, std::invalid_argument);
}

}  // namespace
}  // namespace lslam
