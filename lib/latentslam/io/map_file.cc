#include "latentslam/io/map_file.h"

#include <fstream>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "latentslam/util/atomic_file.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/json_integer.h"

namespace lslam {
using Json = nlohmann::json;

namespace {

PoseCellPosition PoseCell(const Json& j) {
  if (!j.is_array() || j.size() != 3) throw std::runtime_error("expected [x, y, th]");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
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
  if (!j.is_object()) throw DataError(path + ": expected a JSON object (an lslam-run map.json), got " + std::string(j.type_name()));
  // Compared as JSON values: a format or version of another type is unsupported, not an exception.
  if (j.value("format", Json()) != Json("lslam-map")) throw DataError(path + ": format: expected \"lslam-map\" (an lslam-run map.json)");
  if (j.value("version", Json()) != Json(1)) throw DataError(path + ": version: unsupported (this build reads 1)");
  return j;
}

}  // namespace

void WriteMapFile(const std::filesystem::path& path, const MapSnapshot& m, const Json& parameters) {
  Json experiences = Json::array(), links = Json::array(), cells = Json::array();
  for (size_t i = 0; i < m.experiences.size(); ++i) {
    const Experience& e = m.experiences[i];
    experiences.push_back({{"id", i}, {"x", e.pose.x}, {"y", e.pose.y}, {"yaw", e.pose.yaw}, {"view_cell", e.view_cell},
                           {"pose_cell", {e.pose_cells.x, e.pose_cells.y, e.pose_cells.th}}});
  }
  for (const ExperienceLink& l : m.links) {
    links.push_back({{"from", l.from}, {"to", l.to}, {"distance_m", l.distance_m}, {"heading_rad", l.heading_rad},
                     {"facing_rad", l.facing_rad}, {"loop_closure", l.loop_closure}});
  }
  for (int id = 0; id < m.view_cells(); ++id) {
    const float* d = m.descriptors.data() + size_t(id) * size_t(m.descriptor_size);
    const PoseCellPosition& at = m.view_cell_poses[size_t(id)];
    cells.push_back({{"id", id}, {"pose_cell", {at.x, at.y, at.th}},
                     {"descriptor", std::vector<float>(d, d + m.descriptor_size)}});
  }
  const Json map = {{"format", "lslam-map"}, {"version", 1}, {"parameters", parameters},
                    {"view_cells", {{"kind", m.kind}, {"descriptor_size", m.descriptor_size}, {"cells", cells}}},
                    {"experiences", experiences}, {"links", links}};
  WriteFileAtomically(path, map.dump() + "\n");
}

Json ReadMapParameters(const std::string& path) {
  const Json j = ReadMapJson(path);
  if (!j.contains("parameters") || !j["parameters"].is_object()) throw DataError(path + ": parameters: missing");
  return j["parameters"];
}

MapSnapshot ReadMapFile(const std::string& path) {
  const Json j = ReadMapJson(path);
  MapSnapshot m;
  m.source = path;
  std::string field = "view_cells";
  try {
    const Json& vc = j.at("view_cells");
    m.kind = vc.at("kind").get<std::string>();
    if (m.kind != "latent" && m.kind != "template") throw std::runtime_error("kind: expected latent or template");
    m.descriptor_size = int(JsonInteger(vc.at("descriptor_size"), 1, kMaxDescriptorSize));
    const Json& cells = vc.at("cells");
    for (size_t i = 0; i < cells.size(); ++i) {
      field = "view_cells.cells[" + std::to_string(i) + "]";
      CheckId(cells[i], i);
      const auto d = cells[i].at("descriptor").get<std::vector<float>>();
      if (int(d.size()) != m.descriptor_size) throw std::runtime_error("descriptor has " + std::to_string(d.size()) + " values, not descriptor_size");
      m.descriptors.insert(m.descriptors.end(), d.begin(), d.end());
      m.view_cell_poses.push_back(PoseCell(cells[i].at("pose_cell")));
    }
    const Json& exps = j.at("experiences");
    for (size_t i = 0; i < exps.size(); ++i) {
      field = "experiences[" + std::to_string(i) + "]";
      CheckId(exps[i], i);
      Experience e;
      e.pose = {exps[i].at("x").get<double>(), exps[i].at("y").get<double>(), exps[i].at("yaw").get<double>()};
      e.view_cell = int(JsonInteger(exps[i].at("view_cell"), 0, std::numeric_limits<int>::max()));
      if (e.view_cell < 0 || e.view_cell >= m.view_cells()) throw std::runtime_error("view_cell refers to no view cell");
      e.pose_cells = PoseCell(exps[i].at("pose_cell"));
      m.experiences.push_back(e);
    }
    const Json& links = j.at("links");
    for (size_t i = 0; i < links.size(); ++i) {
      field = "links[" + std::to_string(i) + "]";
      ExperienceLink l;
      l.from = int(JsonInteger(links[i].at("from"), 0, std::numeric_limits<int>::max()));
      l.to = int(JsonInteger(links[i].at("to"), 0, std::numeric_limits<int>::max()));
      l.distance_m = links[i].at("distance_m").get<double>();
      l.heading_rad = links[i].at("heading_rad").get<double>();
      l.facing_rad = links[i].at("facing_rad").get<double>();
      l.loop_closure = links[i].value("loop_closure", false);  // absent in maps saved before it
      const int n = int(m.experiences.size());
      if (l.from < 0 || l.from >= n || l.to < 0 || l.to >= n) throw std::runtime_error("refers to no experience");
      m.links.push_back(l);
    }
  } catch (const std::exception& e) {
    throw DataError(path + ": " + field + ": " + e.what());
  }
  return m;
}

}  // namespace lslam
