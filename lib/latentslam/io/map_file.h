// map.json, the saved map (docs/runtime.md): format "lslam-map", version 1. It holds the
// parameters that made the map, the view cells with their descriptors and pose-cell places, the
// experiences and the links: what --load-map continues from.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "latentslam/slam/map_snapshot.h"

namespace lslam {

// The largest descriptor a map may hold: a 1024 x 1024 template (view_cells.template_width/height).
inline constexpr int kMaxDescriptorSize = 1 << 20;

// Writes `map` atomically; `parameters` is the resolved config that made it.
void WriteMapFile(const std::filesystem::path& path, const MapSnapshot& map, const nlohmann::json& parameters);

// Throws DataError "<file>: <field>: <problem>" when the file is not a map of this format, or
// its ids are not 0, 1, 2, ... in order.
MapSnapshot ReadMapFile(const std::string& path);

// The resolved config a map was made with (its "parameters"); DataError when absent.
nlohmann::json ReadMapParameters(const std::string& path);

}  // namespace lslam
