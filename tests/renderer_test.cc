#include "latentslam/synth/renderer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lslam::synth {
namespace {

constexpr float kNorth = 1.5707963f;  // yaw facing +y, along the aisles

std::vector<uint8_t> RenderAt(const Renderer& r, Eigen::Vector3f p, float yaw, float* depth = nullptr) {
  std::vector<uint8_t> rgb(size_t(r.width()) * size_t(r.height()) * 3);
  r.Render(CameraPose{p, yaw, 0, 0}, 1, rgb.data(), depth);
  return rgb;
}

double MeanAbsDiff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return sum / double(a.size());
}

// Perceptual aliasing by construction: two different aisles look more like each other than
// either looks like the blank end wall, yet they are not identical.
TEST(RendererTest, DifferentAislesLookAlike) {
  const Scene scene = BuildScene(LayoutOptions{}, 7);
  const Renderer r(scene, CameraOptions{});
  const auto aisle1 = RenderAt(r, {4.5f, 17.0f, 1.3f}, kNorth);
  const auto aisle2 = RenderAt(r, {7.1f, 17.0f, 1.3f}, kNorth);
  const auto wall = RenderAt(r, {5.8f, 28.9f, 1.3f}, kNorth);  // 1.1 m from the far end wall
  const double d12 = MeanAbsDiff(aisle1, aisle2);
  EXPECT_LT(d12, MeanAbsDiff(aisle1, wall));
  EXPECT_LT(d12, MeanAbsDiff(aisle2, wall));
  EXPECT_GT(d12, 1.0);  // alike, not the same
}

TEST(RendererTest, DeterministicForASeedAndDepthIsMetric) {
  const Scene scene = BuildScene(LayoutOptions{}, 7);
  CameraOptions cam;
  cam.noise_std = 0;
  const Renderer r(scene, cam);
  std::vector<float> depth(size_t(cam.width) * size_t(cam.height));
  const auto a = RenderAt(r, {5.8f, 28.0f, 1.5f}, kNorth, depth.data());
  const auto b = RenderAt(r, {5.8f, 28.0f, 1.5f}, kNorth);
  EXPECT_EQ(a, b);
  // Straight ahead is the end wall at y = 30, 2 m away.
  const size_t centre = size_t(cam.height / 2) * size_t(cam.width) + size_t(cam.width / 2);
  EXPECT_NEAR(depth[centre], 2.0f, 0.02f);
  // Looking down the aisle, the centre pixel sees the far wall ~13 m away, farther than the
  // rack beside the camera.
  const auto aisle = RenderAt(r, {4.5f, 16.0f, 1.3f}, kNorth, depth.data());
  EXPECT_GT(depth[centre], 12.0f);
  EXPECT_LT(depth[size_t(cam.height / 2) * size_t(cam.width)], 3.0f);  // left edge: the rack
}

TEST(RendererTest, CeilingLightsAreBrightFloorIsTiledBlue) {
  const Scene scene = BuildScene(LayoutOptions{}, 7);
  CameraOptions cam;
  cam.noise_std = 0;
  const Renderer r(scene, cam);
  // Looking straight up under a light row (lane x = 4.5, a light spans y 0.8 ... 2.0).
  std::vector<uint8_t> up(size_t(cam.width) * size_t(cam.height) * 3);
  r.Render(CameraPose{{4.5f, 1.4f, 1.5f}, 0, 1.5707963f, 0}, 1, up.data());
  const size_t c = (size_t(cam.height / 2) * size_t(cam.width) + size_t(cam.width / 2)) * 3;
  EXPECT_GT(up[c], 240);
  // Looking straight down: the floor is blue-green grey (blue and green above red).
  std::vector<uint8_t> down(up.size());
  r.Render(CameraPose{{3.0f, 5.0f, 1.5f}, 0, -1.5707963f, 0}, 1, down.data());
  EXPECT_GT(down[c + 2], down[c]);
  EXPECT_GT(down[c + 1], down[c]);
}

}  // namespace
}  // namespace lslam::synth
