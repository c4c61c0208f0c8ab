#include "latentslam/synth/synth_config.h"

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <tuple>

#include "latentslam/util/errors.h"

namespace lslam::synth {
namespace fs = std::filesystem;
namespace {

// Does the segment a-b pass through the box's footprint (grown by `margin`)?
bool SegmentHitsBox(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Box& box, float margin) {
  const Eigen::Vector2f lo = box.min.head<2>().array() - margin, hi = box.max.head<2>().array() + margin;
  float t0 = 0, t1 = 1;
  const Eigen::Vector2f d = b - a;
  for (int k = 0; k < 2; ++k) {
    if (std::fabs(d[k]) < 1e-9f) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    float ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

std::string Point(const std::vector<double>& w) {
  std::ostringstream s;
  s << "(" << w[0] << ", " << w[1] << ")";
  return s.str();
}

}  // namespace

void CheckSynthConfig(const SynthConfig& c, const Scene& scene, const std::string& origin) {
  const auto fail = [&](const std::string& key, const std::string& problem) {
    throw ConfigError(origin + ": " + key + ": " + problem);
  };
  const CameraEffectsOptions& e = c.camera_effects;
  for (const auto& [low, high, name] :
       {std::tuple{e.gain_min, e.gain_max, "gain"}, std::tuple{e.gamma_min, e.gamma_max, "gamma"},
        std::tuple{e.hfov_min_deg, e.hfov_max_deg, "hfov"}}) {
    const std::string key = std::string("camera_effects.") + name + (name[0] == 'h' ? "_min_deg" : "_min");
    if (low > high) fail(key, "must be at most its _max");
  }
  const RouteOptions& r = c.route;
  if (r.waypoints.size() < 2) fail("route.waypoints", "needs at least two [x, y] waypoints");
  // Each leg is checked against every box: bounded as the scene is (20,000 waypoints took 12 s).
  if (r.waypoints.size() > kMaxWaypoints) {
    fail("route.waypoints", std::to_string(r.waypoints.size()) + " waypoints, more than the route's budget of " +
                                std::to_string(kMaxWaypoints));
  }
  if (r.height_min >= r.height_max) fail("route.height_min", "must be below route.height_max");
  if (r.height_max > c.scene.ceiling - 0.3) fail("route.height_max", "too close to the ceiling");
  constexpr double kWallMargin = 0.3;
  for (size_t i = 0; i < r.waypoints.size(); ++i) {
    const std::string key = "route.waypoints[" + std::to_string(i) + "]";
    const auto& w = r.waypoints[i];
    if (w.size() != 2) fail(key, "expected [x, y], got " + std::to_string(w.size()) + " numbers");
    if (w[0] < kWallMargin || w[0] > c.scene.width - kWallMargin || w[1] < kWallMargin ||
        w[1] > c.scene.length - kWallMargin) {
      std::ostringstream m;
      m << Point(w) << " is outside the " << c.scene.width << " x " << c.scene.length << " m hall (or within "
        << kWallMargin << " m of a wall)";
      fail(key, m.str());
    }
  }
  // Every leg, including the closing one of a loop, must stay clear of racks and objects that
  // reach into the flying heights.
  const size_t legs = r.loop ? r.waypoints.size() : r.waypoints.size() - 1;
  for (size_t i = 0; i < legs; ++i) {
    const auto& a = r.waypoints[i];
    const auto& b = r.waypoints[(i + 1) % r.waypoints.size()];
    const Eigen::Vector2f pa{float(a[0]), float(a[1])}, pb{float(b[0]), float(b[1])};
    for (const auto* list : {&scene.rack_footprints, &scene.boxes}) {
      for (const Box& box : *list) {
        if (box.max.z() < float(r.height_min) - 0.2f) continue;
        if (SegmentHitsBox(pa, pb, box, 0.25f)) {
          std::ostringstream m;
          m << "the leg " << Point(a) << " -> " << Point(b) << " passes through an obstacle at x [" << box.min.x()
            << ", " << box.max.x() << "], y [" << box.min.y() << ", " << box.max.y() << "]";
          fail("route.waypoints[" + std::to_string(i) + "]", m.str());
        }
      }
    }
  }
}

fs::path PresetDir() {
  if (const char* env = std::getenv("LSLAM_SYNTH_PRESETS"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share/latentslam/configs/synth";
    if (fs::is_directory(installed, ec)) return installed;
  }
  return fs::path(LSLAM_SOURCE_CONFIG_DIR) / "synth";
}

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(PresetDir(), ec)) {
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

fs::path PresetPath(const std::string& name) {
  const fs::path p = PresetDir() / (name + ".json");
  if (name.find('/') == std::string::npos && fs::is_regular_file(p)) return p;
  std::string known;
  for (const auto& n : PresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw ConfigError("--preset " + name + ": unknown preset (known: " + known + "; in " + PresetDir().string() + ")");
}

}  // namespace lslam::synth
