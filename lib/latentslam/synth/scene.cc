#include "latentslam/synth/scene.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "latentslam/util/errors.h"
#include "latentslam/util/random.h"

namespace lslam::synth {
namespace {

using Color = std::array<uint8_t, 3>;

uint8_t Channel(double v) { return static_cast<uint8_t>(std::clamp(v, 0.0, 255.0)); }

Color Jitter(Random& rng, Color c, double amount) {
  const double k = rng.Uniform(-amount, amount);
  return {Channel(c[0] + k + rng.Uniform(-6, 6)), Channel(c[1] + k + rng.Uniform(-6, 6)),
          Channel(c[2] + k + rng.Uniform(-6, 6))};
}

void AddBox(Scene& s, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, Color c, Material m) {
  s.boxes.push_back(Box{lo, hi, c, m});
}

const Color kUpright{120, 128, 138};
const Color kBoardColor{170, 174, 180};

// An item on a shelf: what it is decides its colour and pattern.
void AddItem(Scene& s, Random& rng, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  const double kind = rng.Uniform();
  if (kind < 0.55) {  // cardboard boxes, the bulk of the lab's shelves
    AddBox(s, lo, hi, Jitter(rng, {172, 128, 82}, 22), Material::kCardboard);
  } else if (kind < 0.72) {  // black or beige equipment
    const Color c = rng.Chance(0.7) ? Color{38, 40, 44} : Color{196, 190, 172};
    AddBox(s, lo, hi, Jitter(rng, c, 10), Material::kEquipment);
  } else if (kind < 0.88) {  // plastic crates in a few strong colours
    static const Color kCrates[] = {{40, 80, 165}, {175, 45, 40}, {215, 180, 45}, {55, 135, 75}, {110, 112, 118}};
    AddBox(s, lo, hi, Jitter(rng, kCrates[rng.Int(0, 4)], 12), Material::kCrate);
  } else {  // white and grey odds and ends
    AddBox(s, lo, hi, Jitter(rng, {215, 215, 210}, 20), Material::kPlain);
  }
}

// A rack's uprights and shelf boards (m), and the least an item and its gap take along a shelf:
// an item is at least 0.12 m wide (the rest of a bay shorter than 0.18 m), its gap 0.02 m.
constexpr float kPost = 0.05f, kBoard = 0.03f, kLeastItemStep = 0.14f;

// The heights of a rack's shelf boards, the lowest just above the floor.
std::vector<float> ShelfLevels(const RackOptions& r) {
  const float h = float(r.height);
  std::vector<float> levels;
  for (int k = 0; k < r.levels; ++k) {
    levels.push_back(r.levels == 1 ? 0.1f : 0.1f + float(k) * (h - 0.1f) / float(r.levels - 1));
  }
  return levels;
}

// The headroom above shelf board k (items are only placed where it is at least 0.08 m).
float ShelfRoom(const std::vector<float>& levels, size_t k) {
  return (k + 1 < levels.size() ? levels[k + 1] - kBoard : levels[k] + 0.5f) - levels[k] - 0.04f;
}

void AddRack(Scene& s, Random& rng, const RackOptions& r, double fill) {
  const float x0 = float(r.x), x1 = float(r.x + r.depth);
  const float y0 = float(r.y), y1 = float(r.y + r.length);
  const float h = float(r.height);
  const float post = kPost, board = kBoard;
  s.rack_footprints.push_back(Box{{x0, y0, 0}, {x1, y1, h}, kUpright, Material::kMetal});
  const float bay = float(r.length / r.bays);
  for (int b = 0; b <= r.bays; ++b) {  // uprights at every bay boundary, front and back
    const float y = std::clamp(y0 + float(b) * bay, y0 + post / 2, y1 - post / 2);
    for (const float x : {x0, x1 - post}) {
      AddBox(s, {x, y - post / 2, 0}, {x + post, y + post / 2, h + 0.05f}, kUpright, Material::kMetal);
    }
  }
  const std::vector<float> levels = ShelfLevels(r);
  for (size_t k = 0; k < levels.size(); ++k) {
    const float z = levels[k];
    AddBox(s, {x0, y0, z - board}, {x1, y1, z}, kBoardColor, Material::kMetal);
    const float room = ShelfRoom(levels, k);
    if (room < 0.08f) continue;
    for (int side = 0; side < 2; ++side) {  // items face both aisles
      for (int b = 0; b < r.bays; ++b) {
        float y = y0 + float(b) * bay + post + 0.02f;
        const float end = y0 + float(b + 1) * bay - post - 0.02f;
        while (y < end - 0.12f) {
          const float w = std::min(float(rng.Uniform(0.18, 0.6)), end - y);
          if (rng.Chance(fill)) {
            const float ih = float(rng.Uniform(0.45, 1.0)) * room;
            const float d = float(rng.Uniform(0.22, 0.38)) * float(r.depth / 0.8);
            const float setback = float(rng.Uniform(0.0, 0.06));
            const float xa = side == 0 ? x0 + setback : x1 - setback - d;
            AddItem(s, rng, {xa, y, z}, {xa + d, y + w, z + ih});
          }
          y += w + float(rng.Uniform(0.02, 0.12));
        }
      }
    }
  }
}

void AddOpenArea(Scene& s, Random& rng, const LayoutOptions& l) {
  const OpenAreaOptions& o = l.open_area;
  const float W = float(l.width);
  const float ymax = float(o.y_max);
  // Desks along the left wall, each with a monitor or two and a panel below.
  for (int i = 0; i < o.desks; ++i) {
    const float y = 1.2f + float(i) * std::max(1.8f, (ymax - 2.4f) / float(std::max(1, o.desks)));
    if (y + 1.6f > ymax) break;
    const Color wood = Jitter(rng, {190, 162, 122}, 12);
    AddBox(s, {0.1f, y, 0.72f}, {0.9f, y + 1.6f, 0.76f}, wood, Material::kPlain);
    AddBox(s, {0.1f, y, 0}, {0.9f, y + 0.05f, 0.72f}, {150, 150, 150}, Material::kMetal);
    AddBox(s, {0.1f, y + 1.55f, 0}, {0.9f, y + 1.6f, 0.72f}, {150, 150, 150}, Material::kMetal);
    const int monitors = rng.Int(1, 2);
    for (int m = 0; m < monitors; ++m) {
      const float my = y + 0.25f + float(m) * 0.7f;
      AddBox(s, {0.25f, my, 0.76f}, {0.32f, my + 0.55f, 1.12f}, {28, 28, 32}, Material::kEquipment);
    }
  }
  // Cabinets along the near end wall.
  for (int i = 0; i < o.cabinets; ++i) {
    const float w = float(rng.Uniform(0.8, 1.2));
    const float x = 1.5f + float(i) * 1.3f;
    if (x + w > W - 0.2f) break;
    AddBox(s, {x, 0.05f, 0}, {x + w, 0.55f, float(rng.Uniform(1.0, 2.0))}, Jitter(rng, {168, 172, 176}, 15),
           Material::kMetal);
  }
  // Machines in the right half of the open area.
  for (int i = 0; i < o.machines; ++i) {
    const float y = 2.2f + float(i) * std::max(2.2f, (ymax - 4.0f) / float(std::max(1, o.machines)));
    const float d = float(rng.Uniform(0.8, 1.3)), len = float(rng.Uniform(0.8, 1.4));
    if (y + len > ymax - 0.5f) break;
    const float x = W - 0.4f - d - float(rng.Uniform(0.0, 1.5));
    static const Color kMachines[] = {{60, 110, 150}, {210, 210, 205}, {90, 95, 100}, {200, 120, 40}};
    AddBox(s, {x, y, 0}, {x + d, y + len, float(rng.Uniform(1.1, 1.8))}, Jitter(rng, kMachines[rng.Int(0, 3)], 10),
           Material::kEquipment);
  }
}

// The middle of every free lane between racks and walls, where light rows run.
std::vector<double> LightLanes(const LayoutOptions& l) {
  std::vector<std::pair<double, double>> spans;  // racks' x extents, sorted
  for (const auto& r : l.racks) spans.emplace_back(r.x, r.x + r.depth);
  std::sort(spans.begin(), spans.end());
  std::vector<double> lanes;
  double left = 0;
  for (const auto& [a, b] : spans) {
    if (a - left >= 0.6) lanes.push_back(0.5 * (left + a));
    left = b;
  }
  if (l.width - left >= 0.6) lanes.push_back(0.5 * (left + l.width));
  return lanes;
}

void AddLights(Scene& s, const LayoutOptions& l) {
  for (const double x : LightLanes(l)) {
    for (double y = 0.8; y + l.light_length < l.length - 0.5; y += l.light_spacing) {
      s.lights.push_back(
          Light{float(x - l.light_width / 2), float(y), float(x + l.light_width / 2), float(y + l.light_length)});
    }
  }
}

}  // namespace

SceneSize BoundSceneSize(const LayoutOptions& l) {
  SceneSize n;
  for (const RackOptions& r : l.racks) {
    n.boxes += 2.0 * (r.bays + 1) + r.levels;  // uprights and boards
    // Each bay and side of a shelf with headroom: at most one item per least step along it
    // (AddRack's loop), whatever the fill.
    const double span = r.length / r.bays - 2 * kPost - 0.04 - 0.12;
    const double slots = l.shelf_fill > 0 && span > 0 ? std::ceil(span / kLeastItemStep) + 1 : 0;
    const std::vector<float> levels = ShelfLevels(r);
    for (size_t k = 0; k < levels.size(); ++k) {
      if (ShelfRoom(levels, k) >= 0.08f) n.boxes += 2.0 * r.bays * slots;
    }
  }
  const OpenAreaOptions& o = l.open_area;
  n.boxes += 5.0 * o.desks + o.cabinets + o.machines;  // a desk: top, two panels, two monitors
  // A row of lights along each lane.
  const double row = std::ceil((l.length - 0.5 - l.light_length - 0.8) / l.light_spacing) + 1;
  n.lights = static_cast<double>(LightLanes(l).size()) * std::max(0.0, row);
  return n;
}

void CheckLayout(const LayoutOptions& l, const std::string& origin) {
  // The scene as a whole, from the layout alone: each key's range allows a hall of millions
  // of boxes (2,000 racks of 1,000 bays and 12 levels: 3.6 GB before the first frame).
  const SceneSize size = BoundSceneSize(l);
  const auto over = [&](double n, double budget, const char* what, const char* keys) {
    if (n <= budget) return;
    std::ostringstream m;
    m << std::fixed << std::setprecision(0) << origin << ": " << keys << ": up to " << n << " " << what << " ("
      << l.racks.size() << " racks), more than the scene's budget of " << budget << " " << what;
    throw ConfigError(m.str());
  };
  over(size.boxes, kMaxSceneBoxes, "boxes", "scene.racks (their number, length, bays and levels), scene.open_area");
  over(size.lights, kMaxSceneLights, "lights", "scene.racks (their number), scene.length, scene.light_spacing");
  for (size_t i = 0; i < l.racks.size(); ++i) {
    const RackOptions& r = l.racks[i];
    const std::string key = "scene.racks[" + std::to_string(i) + "]";
    if (r.x < 0 || r.y < 0 || r.x + r.depth > l.width || r.y + r.length > l.length) {
      std::ostringstream m;
      m << origin << ": " << key << ": rack [" << r.x << ", " << r.x + r.depth << "] x [" << r.y << ", "
        << r.y + r.length << "] m is outside the " << l.width << " x " << l.length << " m hall";
      throw ConfigError(m.str());
    }
    if (r.height > l.ceiling) throw ConfigError(origin + ": " + key + ".height: above the ceiling");
    for (size_t j = 0; j < i; ++j) {
      const RackOptions& q = l.racks[j];
      if (r.x < q.x + q.depth && q.x < r.x + r.depth && r.y < q.y + q.length && q.y < r.y + r.length) {
        throw ConfigError(origin + ": " + key + ": overlaps scene.racks[" + std::to_string(j) + "]");
      }
    }
  }
  if (l.open_area.y_max > l.length) {
    throw ConfigError(origin + ": scene.open_area.y_max: beyond the hall's length");
  }
}

Scene BuildScene(const LayoutOptions& l, uint64_t seed) {
  Scene s;
  s.hall = {float(l.width), float(l.length), float(l.ceiling)};
  s.tile_size = float(l.tile_size);
  Random rng(seed);
  for (const auto& r : l.racks) AddRack(s, rng, r, l.shelf_fill);
  AddOpenArea(s, rng, l);
  AddLights(s, l);
  return s;
}

}  // namespace lslam::synth
