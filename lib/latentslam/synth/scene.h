// The synthetic warehouse: a hall with walls, racks of shelves loaded with boxes, ceiling strip
// lights and an open area with desks, machines and cabinets, all as axis-aligned boxes. Built
// procedurally from a layout (JSON-configurable) and a seed, modelled on the real lab
// (shared/docs/lab-layout.md): similar aisles look alike but are not identical.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "latentslam/util/config.h"

namespace lslam::synth {

// Surface kinds: each is shaded with its own procedural pattern.
enum class Material : uint8_t { kPlain, kCardboard, kMetal, kEquipment, kCrate };

struct Box {
  Eigen::Vector3f min, max;
  std::array<uint8_t, 3> color;
  Material material = Material::kPlain;
};

// A ceiling strip light: an emissive rectangle on the ceiling.
struct Light {
  float x0, y0, x1, y1;
};

// One row of shelving, running along y.
struct RackOptions {
  double x = 2.8;        // left edge (m)
  double y = 14.3;       // near end (m)
  double length = 13.5;  // along y
  double depth = 0.8;    // along x
  double height = 2.0;
  int bays = 7;
  int levels = 5;  // shelf boards, the lowest just above the floor
};

struct OpenAreaOptions {
  double y_max = 13.0;  // the open part of the hall is 0 <= y <= y_max
  int desks = 6;
  int machines = 4;
  int cabinets = 6;
};

struct LayoutOptions {
  double width = 10.0;   // hall, along x (m)
  double length = 30.0;  // along y
  double ceiling = 3.6;
  double tile_size = 0.6;
  std::vector<RackOptions> racks = {
      {2.8, 14.3, 13.5, 0.8, 2.0, 7, 5},
      {5.4, 14.3, 13.5, 0.8, 2.0, 7, 5},
      {8.0, 14.3, 13.5, 0.8, 2.0, 7, 5},
  };
  double shelf_fill = 0.85;    // chance that a shelf slot holds an item
  double light_spacing = 2.4;  // along each lane (m)
  double light_length = 1.2;
  double light_width = 0.18;
  OpenAreaOptions open_area;
};

template <class V>
void VisitFields(V& v, RackOptions& o) {
  v("x", o.x, config::Between(-1000, 1000));
  v("y", o.y, config::Between(-1000, 1000));
  v("length", o.length, config::Between(0.5, 1000));
  v("depth", o.depth, config::Between(0.2, 100));
  v("height", o.height, config::Between(0.3, 100));
  v("bays", o.bays, config::Between(1, 1000));
  v("levels", o.levels, config::Between(1, 12));
}

template <class V>
void VisitFields(V& v, OpenAreaOptions& o) {
  v("y_max", o.y_max, config::Between(0, 1000));
  v("desks", o.desks, config::Between(0, 10000));
  v("machines", o.machines, config::Between(0, 10000));
  v("cabinets", o.cabinets, config::Between(0, 10000));
}

template <class V>
void VisitFields(V& v, LayoutOptions& o) {
  v("width", o.width, config::Between(2, 1000));
  v("length", o.length, config::Between(2, 1000));
  v("ceiling", o.ceiling, config::Between(2, 100));
  v("tile_size", o.tile_size, config::Between(0.05, 100));
  v("racks", o.racks);
  v("shelf_fill", o.shelf_fill, config::Between(0, 1));
  v("light_spacing", o.light_spacing, config::Between(0.2, 1000));
  v("light_length", o.light_length, config::Between(0.05, 100));
  v("light_width", o.light_width, config::Between(0.02, 100));
  v("open_area", o.open_area);
}

struct Scene {
  Eigen::Vector3f hall;  // the hall is [0, hall.x] x [0, hall.y] x [0, hall.z]
  float tile_size = 0.6f;
  std::vector<Box> boxes;
  std::vector<Light> lights;
  std::vector<Box> rack_footprints;  // one per rack row (for route checks and plans)
};

// Upper bounds on what BuildScene makes of a layout, from the layout alone (nothing is built):
// every shelf slot holding the narrowest item, every lane a row of lights.
struct SceneSize {
  double boxes = 0;
  double lights = 0;  // every ceiling pixel is shaded against each light
};
SceneSize BoundSceneSize(const LayoutOptions& layout);

// The scene's budget as a whole. The lab's bound is under 4,000 boxes and 70 lights.
inline constexpr double kMaxSceneBoxes = 1'000'000;
inline constexpr double kMaxSceneLights = 2'000;

// Checks the layout (its size within the budget, racks inside the hall, not overlapping);
// throws ConfigError naming `origin` and the key paths.
void CheckLayout(const LayoutOptions& layout, const std::string& origin);
// CheckLayout, in every config::Parse of a config holding a layout.
inline void CheckFields(const config::Reader& r, const LayoutOptions& layout) {
  CheckLayout(layout, r.origin().Where(r.path()));
}

// Builds the scene. The same layout and seed give the same scene.
Scene BuildScene(const LayoutOptions& layout, uint64_t seed);

}  // namespace lslam::synth
