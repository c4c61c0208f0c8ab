#include "latentslam/io/map_file.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "latentslam/util/atomic_file.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/json_integer.h"
#include "latentslam/util/utf8.h"

namespace lslam {
using Json = nlohmann::json;

namespace {

// A number of the file as a double; std::runtime_error naming `what` when it is not one, not
// finite (JSON has no NaN, but 1e999 reads as inf), or outside [min, max].
double Number(const Json& j, const std::string& what, double min, double max) {
  if (!j.is_number()) throw std::runtime_error(what + ": expected a number, got " + Printable(j.dump(), 40));
  const double v = j.get<double>();
  if (!(v >= min && v <= max)) {
    throw std::runtime_error(what + ": " + Printable(j.dump(), 40) + " is out of range [" +
                             Printable(Json(min).dump(), 24) + ", " + Printable(Json(max).dump(), 24) + "]");
  }
  return v;
}

// An angle as the runtime writes it (WrapAngle, atan2): [-pi, pi], with a little room for the
// decimal round trip.
double Angle(const Json& j, const std::string& what) { return Number(j, what + " (radians)", -kPi - 1e-9, kPi + 1e-9); }

// A place in the map's own pose-cell grid: x, y in [0, dim_xy), th in [0, dim_th).
PoseCellPosition PoseCell(const Json& j, const PoseCellGrid& grid) {
  if (!j.is_array() || j.size() != 3) throw std::runtime_error("pose_cell: expected [x, y, th]");
  const auto in = [&](size_t k, int dim) {
    const double v = j[k].is_number() ? j[k].get<double>() : Number(j[k], "pose_cell", 0, dim);  // (says it)
    if (!(v >= 0 && v < dim)) {
      throw std::runtime_error("pose_cell: " + Printable(j[k].dump(), 40) + " is outside the grid [0, " +
                               std::to_string(dim) + ")");
    }
    return v;
  };
  return {in(0, grid.dim_xy), in(1, grid.dim_xy), in(2, grid.dim_th)};
}

// The grid the map was made on (its parameters' pose_cells; the defaults when a map has none),
// within the config's own bounds (slam/pose_cells.h).
PoseCellGrid MapGrid(const Json& j) {
  PoseCellGrid grid;
  const Json pc = j.contains("parameters") && j["parameters"].is_object()
                      ? j["parameters"].value("pose_cells", Json::object())
                      : Json::object();
  if (!pc.is_object()) throw DataError("parameters.pose_cells: expected an object");
  try {
    if (pc.contains("dim_xy")) grid.dim_xy = int(JsonInteger(pc["dim_xy"], 3, 256));
    if (pc.contains("dim_th")) grid.dim_th = int(JsonInteger(pc["dim_th"], 3, 360));
  } catch (const std::runtime_error& e) {
    throw DataError(std::string("parameters.pose_cells: ") + e.what());
  }
  return grid;
}

// Cosine matching needs a direction: lslam-run stores latent descriptors as unit vectors
// (docs/runtime.md), so a zero, huge or non-finite one is damage. Templates are intensities in
// [0, 1] (slam/template_view_cells.h).
void CheckDescriptor(const std::vector<float>& d, ViewCellKind kind) {
  double sum = 0;
  for (size_t k = 0; k < d.size(); ++k) {
    const double v = d[k];
    if (!std::isfinite(v)) throw std::runtime_error("descriptor[" + std::to_string(k) + "]: not a finite number");
    // A few ulps of slack: an area resize's float weights can add up to 1 + 2^-23 on a white block.
    if (kind == ViewCellKind::kTemplate && !(v >= -1e-6 && v <= 1 + 1e-6)) {
      throw std::runtime_error("descriptor[" + std::to_string(k) + "]: " + Json(d[k]).dump() +
                               " is not a template intensity in [0, 1]");
    }
    sum += v * v;
  }
  if (kind == ViewCellKind::kLatent && !(std::abs(std::sqrt(sum) - 1) <= kUnitTolerance)) {
    char length[32];
    std::snprintf(length, sizeof length, "%.6g", std::sqrt(sum));
    throw std::runtime_error(std::string("descriptor: length ") + length +
                             ", not 1 (latent descriptors are stored as unit vectors for cosine matching)");
  }
}

// Ids are positions: experience i and view cell i have id i (links and experiences refer to
// them by it), so a duplicate or a gap means the file was edited or damaged.
void CheckId(const Json& item, size_t position) {
  const long long id = JsonInteger(item.at("id"), 0, std::numeric_limits<int>::max());
  if (id != static_cast<long long>(position)) {
    throw std::runtime_error("id " + std::to_string(id) + " at position " + std::to_string(position) +
                             " (ids must be 0, 1, 2, ... in order: a duplicate or a gap)");
  }
}

Json ReadMapJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DataError(path + ": cannot open map file");
  const Json j = Json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw DataError(path + ": not valid JSON");
  if (!j.is_object())
    throw DataError(path + ": expected a JSON object (an lslam-run map.json), got " + std::string(j.type_name()));
  // Compared as JSON values: a format or version of another type is unsupported, not an exception.
  if (j.value("format", Json()) != Json("lslam-map"))
    throw DataError(path + ": format: expected \"lslam-map\" (an lslam-run map.json)");
  if (j.value("version", Json()) != Json(1)) throw DataError(path + ": version: unsupported (this build reads 1)");
  return j;
}

}  // namespace

void WriteMapFile(const std::filesystem::path& path, const MapSnapshot& m, const Json& parameters) {
  Json experiences = Json::array(), links = Json::array(), cells = Json::array();
  for (size_t i = 0; i < m.experiences.size(); ++i) {
    const Experience& e = m.experiences[i];
    experiences.push_back({{"id", i},
                           {"x", e.pose.x},
                           {"y", e.pose.y},
                           {"yaw", e.pose.yaw},
                           {"view_cell", e.view_cell},
                           {"pose_cell", {e.pose_cells.x, e.pose_cells.y, e.pose_cells.th}}});
  }
  for (const ExperienceLink& l : m.links) {
    links.push_back({{"from", l.from},
                     {"to", l.to},
                     {"distance_m", l.distance_m},
                     {"heading_rad", l.heading_rad},
                     {"facing_rad", l.facing_rad},
                     {"loop_closure", l.loop_closure}});
  }
  for (int id = 0; id < m.view_cells(); ++id) {
    const float* d = m.descriptors.data() + size_t(id) * size_t(m.descriptor_size);
    const PoseCellPosition& at = m.view_cell_poses[size_t(id)];
    cells.push_back(
        {{"id", id}, {"pose_cell", {at.x, at.y, at.th}}, {"descriptor", std::vector<float>(d, d + m.descriptor_size)}});
  }
  const Json map = {{"format", "lslam-map"},
                    {"version", 1},
                    {"parameters", parameters},
                    {"view_cells", {{"kind", Name(m.kind)}, {"descriptor_size", m.descriptor_size}, {"cells", cells}}},
                    {"experiences", experiences},
                    {"links", links}};
  WriteFileAtomically(path, map.dump() + "\n");
}

Json ReadMapParameters(const std::string& path) {
  const Json j = ReadMapJson(path);
  if (!j.contains("parameters") || !j["parameters"].is_object()) throw DataError(path + ": parameters: missing");
  return j["parameters"];
}

MapSnapshot ReadMapFile(const std::string& path, const PoseCellGrid* run_grid) {
  const Json j = ReadMapJson(path);
  MapSnapshot m;
  m.source = path;
  std::string field = "parameters.pose_cells";
  try {
    const PoseCellGrid grid = MapGrid(j);
    if (run_grid != nullptr && (grid.dim_xy != run_grid->dim_xy || grid.dim_th != run_grid->dim_th)) {
      const auto text = [](const PoseCellGrid& g) {
        return std::to_string(g.dim_xy) + " x " + std::to_string(g.dim_xy) + " x " + std::to_string(g.dim_th);
      };
      throw std::runtime_error("the map's pose-cell grid is " + text(grid) +
                               " (dim_xy x dim_xy x dim_th), this run's " + text(*run_grid) +
                               ": its places would land elsewhere");
    }
    field = "view_cells";
    const Json& vc = j.at("view_cells");
    if (!config::FromName(vc.at("kind").get<std::string>(), kViewCellKindNames, m.kind)) {
      throw std::runtime_error("kind: expected latent or template");
    }
    m.descriptor_size = int(JsonInteger(vc.at("descriptor_size"), 1, kMaxDescriptorSize));
    const Json& cells = vc.at("cells");
    for (size_t i = 0; i < cells.size(); ++i) {
      field = "view_cells.cells[" + std::to_string(i) + "]";
      CheckId(cells[i], i);
      const auto d = cells[i].at("descriptor").get<std::vector<float>>();
      if (int(d.size()) != m.descriptor_size)
        throw std::runtime_error("descriptor has " + std::to_string(d.size()) + " values, not descriptor_size");
      CheckDescriptor(d, m.kind);
      m.descriptors.insert(m.descriptors.end(), d.begin(), d.end());
      m.view_cell_poses.push_back(PoseCell(cells[i].at("pose_cell"), grid));
    }
    const Json& exps = j.at("experiences");
    for (size_t i = 0; i < exps.size(); ++i) {
      field = "experiences[" + std::to_string(i) + "]";
      CheckId(exps[i], i);
      Experience e;
      e.pose = {Number(exps[i].at("x"), "x (m)", -kMaxMapPositionM, kMaxMapPositionM),
                Number(exps[i].at("y"), "y (m)", -kMaxMapPositionM, kMaxMapPositionM), Angle(exps[i].at("yaw"), "yaw")};
      // -1: a node made on a frame without a view (experience_map.new_experience_m).
      e.view_cell = int(JsonInteger(exps[i].at("view_cell"), -1, std::numeric_limits<int>::max()));
      if (e.view_cell >= m.view_cells()) throw std::runtime_error("view_cell refers to no view cell");
      e.pose_cells = PoseCell(exps[i].at("pose_cell"), grid);
      m.experiences.push_back(e);
    }
    const Json& links = j.at("links");
    for (size_t i = 0; i < links.size(); ++i) {
      field = "links[" + std::to_string(i) + "]";
      ExperienceLink l;
      l.from = int(JsonInteger(links[i].at("from"), 0, std::numeric_limits<int>::max()));
      l.to = int(JsonInteger(links[i].at("to"), 0, std::numeric_limits<int>::max()));
      // Two experiences within the position bound are at most twice it apart.
      l.distance_m = Number(links[i].at("distance_m"), "distance_m", 0, 2 * kMaxMapPositionM);
      l.heading_rad = Angle(links[i].at("heading_rad"), "heading_rad");
      l.facing_rad = Angle(links[i].at("facing_rad"), "facing_rad");
      l.loop_closure = links[i].value("loop_closure", false);  // absent in maps saved before it
      const int n = int(m.experiences.size());
      if (l.from < 0 || l.from >= n || l.to < 0 || l.to >= n) throw std::runtime_error("refers to no experience");
      m.links.push_back(l);
    }
  } catch (const DataError& e) {
    throw DataError(path + ": " + e.what());
  } catch (const std::exception& e) {
    throw DataError(path + ": " + field + ": " + e.what());
  }
  return m;
}

}  // namespace lslam
