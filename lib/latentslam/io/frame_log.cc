#include "latentslam/io/frame_log.h"

#include <fstream>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "latentslam/util/errors.h"
#include "latentslam/util/json_integer.h"

namespace lslam {
namespace fs = std::filesystem;
using Json = nlohmann::json;

void FrameLogWriter::Add(int64_t frame, double timestamp, const FrameResult& r) {
  const Json row = {{"frame", frame},
                    {"timestamp", timestamp},
                    {"view_cell", r.view.cell},
                    {"new_cell", r.view.created},
                    {"best_cell", r.view.best_cell},
                    {"distance", r.view.best_cell >= 0 ? Json(r.view.best_distance) : Json(nullptr)},
                    {"experience", r.experience.experience},
                    {"offset", {r.offset.x, r.offset.y, r.offset.yaw}},
                    {"new_experience", r.experience.created},
                    {"loop_closure", r.experience.loop_closure},
                    {"refused_closure", r.experience.refused_closure},
                    {"odometry_bridged", r.odometry.bridged},
                    {"odometry_reset", r.odometry.reset},
                    {"ms",
                     {{"view_cells", r.ms_view},
                      {"pose_cells", r.ms_pose_cells},
                      {"experience_map", r.ms_experience},
                      {"total", r.ms_total}}}};
  const std::string line = row.dump() + "\n";
  std::fputs(line.c_str(), file_.get());
}

std::vector<FrameLogRow> ReadFrameLog(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw DataError(path.string() + ": missing (not an lslam-run output folder?)");
  std::vector<FrameLogRow> rows;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const std::string where = path.string() + ": line " + std::to_string(line_no);
    const Json j = Json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw DataError(where + ": not valid JSON");
    FrameLogRow r;
    // An integer field, -1 when absent (JsonInteger: a float out of range is no integer).
    const auto index = [&](const char* key) -> long long {
      return j.contains(key) ? JsonInteger(j[key], -1, std::numeric_limits<int>::max()) : -1;
    };
    try {
      r.frame = index("frame");
      r.timestamp = j.value("timestamp", 0.0);
      r.view_cell = int(index("view_cell"));
      r.new_cell = j.value("new_cell", false);
      r.best_cell = int(index("best_cell"));
      if (j.contains("distance") && j["distance"].is_number()) r.distance = j["distance"].get<double>();
      r.experience = int(index("experience"));
      if (j.contains("offset")) {
        const auto o = j["offset"].get<std::vector<double>>();
        if (o.size() != 3) throw DataError(where + ": offset: expected [x, y, yaw]");
        r.offset = {o[0], o[1], o[2]};
      }
      r.new_experience = j.value("new_experience", false);
      r.loop_closure = j.value("loop_closure", false);
      r.refused_closure = j.value("refused_closure", false);
      r.odometry_bridged = j.value("odometry_bridged", false);
      r.odometry_reset = j.value("odometry_reset", false);
    } catch (const DataError&) {
      throw;
    } catch (const std::exception& e) {  // nlohmann's type errors and JsonInteger's
      throw DataError(where + ": " + Printable(e.what(), 200));
    }
    rows.push_back(r);
  }
  return rows;
}

}  // namespace lslam
