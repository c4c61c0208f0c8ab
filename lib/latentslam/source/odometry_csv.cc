#include "latentslam/source/odometry_csv.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "latentslam/util/errors.h"
#include "latentslam/util/text.h"
#include "latentslam/util/utf8.h"

namespace lslam {

namespace {

bool Blank(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; });
}

// One CSV file read line by line, every error naming the file, the line and the column.
class CsvReader {
 public:
  explicit CsvReader(const std::string& csv) : csv_(csv), in_(csv) {
    if (!in_) throw DataError(csv + ": odometry: cannot be opened");
  }

  [[noreturn]] void Fail(const std::string& where, const std::string& problem) const {
    throw DataError(csv_ + ": line " + std::to_string(number_) + where + ": " + problem);
  }
  int line_number() const { return number_; }
  void set_line_number(int n) { number_ = n; }

  // The header row (lower-cased names; a UTF-8 BOM dropped); fails when there is none.
  void ReadHeader() {
    std::string line;
    while (std::getline(in_, line)) {
      ++number_;
      if (number_ == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
      if (!Blank(line)) {
        header_ = SplitCsvFields(line);
        break;
      }
    }
    if (header_.empty()) {
      number_ = std::max(number_, 1);
      Fail("", "no header row (expected columns x, y, yaw, or vx, vy, vyaw, and optionally z, timestamp, frame)");
    }
    for (std::string& h : header_) {
      for (char& c : h) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    for (const std::string& h : header_) names_ += (names_.empty() ? "" : ", ") + Printable(h);
    if (names_.size() > 200) names_ = names_.substr(0, 200) + "...";
  }

  // The column named `name`, or -1; a name given twice fails.
  int Find(const std::string& name) const {
    int found = -1;
    for (size_t i = 0; i < header_.size(); ++i) {
      if (header_[i] != name) continue;
      if (found >= 0) Fail(", column " + name, "named twice in the header");
      found = static_cast<int>(i);
    }
    return found;
  }
  int Require(const std::string& name) const {
    const int i = Find(name);
    if (i < 0) Fail(", column " + name, "missing from the header (it names: " + names_ + ")");
    return i;
  }
  const std::string& column(int c) const { return header_[static_cast<size_t>(c)]; }

  // Fails when the current row has more fields than the header names.
  void CheckFieldCount() const {
    if (fields_.size() > header_.size()) {
      Fail("", "has " + std::to_string(fields_.size()) + " fields, the header " + std::to_string(header_.size()));
    }
  }

  // The next row that is not blank, split into fields; false at the end.
  bool NextRow() {
    std::string line;
    while (std::getline(in_, line)) {
      ++number_;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (Blank(line)) continue;
      fields_ = SplitCsvFields(line);
      return true;
    }
    return false;
  }

  // Column `col` of the current row as a finite number within [-limit, limit] `unit`.
  double Value(int col, double limit, const char* unit) const {
    const std::string& name = column(col);
    if (static_cast<size_t>(col) >= fields_.size()) {
      Fail(", column " + name, "missing (the row has " + std::to_string(fields_.size()) + " fields, the header " +
                                   std::to_string(header_.size()) + ")");
    }
    const std::string& text = fields_[static_cast<size_t>(col)];
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) {
      Fail(", column " + name, "'" + Printable(text) + "' is not a finite number");
    }
    if (std::fabs(v) > limit) {
      Fail(", column " + name,
           Printable(text) + " is outside [-" + NumberText(limit) + ", " + NumberText(limit) + "] " + unit);
    }
    return v;
  }

 private:
  std::string csv_;
  std::ifstream in_;
  int number_ = 0;
  std::vector<std::string> header_, fields_;
  std::string names_;  // the header's names, for messages
};

}  // namespace

CsvOdometry ReadOdometryCsv(const std::string& csv, size_t images, const std::string& dir) {
  CsvReader r(csv);
  r.ReadHeader();
  CsvOdometry out;
  // Absolute poses (x, y, yaw), or body-frame velocities (vx forward, vy left in m/s, vyaw in
  // rad/s) when there is no x column but a vx one.
  out.velocity = r.Find("x") < 0 && r.Find("vx") >= 0;
  const int cx = r.Require(out.velocity ? "vx" : "x"), cy = r.Require(out.velocity ? "vy" : "y"),
            cyaw = r.Require(out.velocity ? "vyaw" : "yaw");
  const int cz = out.velocity ? -1 : r.Find("z"), cframe = r.Find("frame");
  int ct = r.Find("timestamp");
  const int ctime = r.Find("time");
  if (ct >= 0 && ctime >= 0) r.Fail(", column time", "both timestamp and time are given");
  if (ct < 0) ct = ctime;

  out.poses.reserve(images);
  const double position = out.velocity ? kMaxCsvSpeed : kMaxCsvPosition;
  const char* position_unit = out.velocity ? "m/s" : "m";
  double first_frame = 0;
  int last_line = r.line_number();
  while (r.NextRow()) {
    last_line = r.line_number();
    if (out.poses.size() == images) r.Fail("", "more rows than the " + std::to_string(images) + " images in " + dir);
    r.CheckFieldCount();
    out.poses.emplace_back(
        static_cast<float>(r.Value(cx, position, position_unit)),
        static_cast<float>(r.Value(cy, position, position_unit)),
        cz >= 0 ? static_cast<float>(r.Value(cz, kMaxCsvPosition, "m")) : 0.0f,
        static_cast<float>(out.velocity ? r.Value(cyaw, kMaxCsvTurnRate, "rad/s") : r.Value(cyaw, kMaxCsvYaw, "rad")));
    if (cframe >= 0) {
      const double fr = r.Value(cframe, kMaxCsvFrame, "(frame numbers)");
      if (out.poses.size() == 1) first_frame = fr;
      const double expected = first_frame + static_cast<double>(out.poses.size() - 1);
      if (fr != expected) {
        r.Fail(", column " + r.column(cframe),
               NumberText(fr) + ", expected " + NumberText(expected) + " (frames count up by one, one row per image)");
      }
    }
    if (ct >= 0) {
      const double t = r.Value(ct, kMaxCsvTime, "s");
      if (!out.timestamps.empty() && !(t > out.timestamps.back())) {
        r.Fail(", column " + r.column(ct),
               NumberText(t) + " is not after the previous row's " + NumberText(out.timestamps.back()));
      }
      out.timestamps.push_back(t);
    }
  }
  if (out.poses.size() != images) {
    r.set_line_number(last_line);
    const size_t rows = out.poses.size();
    r.Fail("", "the file ends after " + std::to_string(rows) + (rows == 1 ? " row" : " rows") + ", but " + dir +
                   " has " + std::to_string(images) + " images");
  }
  return out;
}

}  // namespace lslam
