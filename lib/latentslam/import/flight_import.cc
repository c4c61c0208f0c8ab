#include "latentslam/import/flight_import.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "latentslam/util/errors.h"

namespace lslam {

namespace {

void CheckIncreasing(const TimedSeries& s, const std::string& source, const char* what, bool strictly) {
  for (size_t i = 1; i < s.t.size(); ++i) {
    if (strictly ? s.t[i] <= s.t[i - 1] : s.t[i] < s.t[i - 1]) {
      throw DataError(fmt::format("{}: {} times do not increase at sample {} ({:.6f} s after {:.6f} s)", source, what,
                                  i, s.t[i], s.t[i - 1]));
    }
  }
}

// The series at time t (within its range). `angle_columns` are interpolated as angles, the
// short way round.
Eigen::VectorXf Interpolate(const TimedSeries& s, double t, const std::vector<int>& angle_columns,
                            const std::vector<double>& resets) {
  const auto hi = std::lower_bound(s.t.begin(), s.t.end(), t);
  if (hi == s.t.begin()) return s.values.row(0).transpose();
  if (hi == s.t.end()) return s.values.row(long(s.t.size()) - 1).transpose();
  const long j = long(hi - s.t.begin()), i = j - 1;
  const double t0 = s.t[size_t(i)], t1 = s.t[size_t(j)];
  const bool reset_between = std::any_of(resets.begin(), resets.end(), [&](double r) { return r > t0 && r <= t1; });
  if (reset_between) return s.values.row(t - t0 < t1 - t ? i : j).transpose();
  const float w = float((t - t0) / (t1 - t0));
  Eigen::VectorXf v = (1 - w) * s.values.row(i).transpose() + w * s.values.row(j).transpose();
  for (const int c : angle_columns) {
    const double a = s.values(i, c), b = s.values(j, c);
    v(c) = float(std::remainder(a + double(w) * std::remainder(b - a, 2 * M_PI), 2 * M_PI));
  }
  return v;
}

// The latest sample at or before t, or zeros before the first.
Eigen::VectorXf Hold(const TimedSeries& s, double t) {
  const auto it = std::upper_bound(s.t.begin(), s.t.end(), t);
  if (it == s.t.begin()) return Eigen::VectorXf::Zero(s.values.cols());
  return s.values.row(long(it - s.t.begin()) - 1).transpose();
}

// The frames of `inner` whose index is within [first, last] (last < 0: no end). Any() reads
// the first of them ahead, so that an empty range is told apart before anything is written.
class FrameRange : public FrameSource {
 public:
  FrameRange(FrameSource& inner, int64_t first, int64_t last) : inner_(inner), first_(first), last_(last) {}
  bool Any() {
    ahead_ = Read(first_frame_);
    return ahead_;
  }
  bool Next(Frame& frame) override {
    if (!ahead_) return Read(frame);
    ahead_ = false;
    std::swap(frame, first_frame_);
    return true;
  }
  double frame_rate_hz() const override { return inner_.frame_rate_hz(); }
  std::string label() const override { return inner_.label(); }

 private:
  bool Read(Frame& frame) {
    while (inner_.Next(frame)) {
      if (last_ >= 0 && frame.index > last_) return false;
      if (frame.index >= first_) return true;
    }
    return false;
  }
  FrameSource& inner_;
  int64_t first_, last_;
  bool ahead_ = false;
  Frame first_frame_;
};

}  // namespace

ImportSummary ImportFrames(FrameSource& frames, int64_t first, int64_t last, const std::filesystem::path& out,
                           int compression_level) {
  if (first < 0 || (last >= 0 && last < first)) {
    throw ConfigError(fmt::format("--first {} --last {}: not a range of frames (0 <= first <= last)", first, last));
  }
  // Two samples at the origin spanning any frame's time: every frame is held there.
  TimedTracks still;
  still.source = frames.label() + " (no odometry)";
  still.odometry.t = {-1e9, 1e9};
  still.odometry.values = RowMatrixXf::Zero(2, 4);
  FrameRange range(frames, first, last);
  if (!range.Any()) {
    throw ConfigError(fmt::format("{}: --first {}: the recording has no frame from there on", frames.label(), first));
  }
  return ImportFlight(range, still, 0.0, out, compression_level);
}

ImportSummary ImportFlight(FrameSource& frames, const TimedTracks& tracks, double offset_s,
                           const std::filesystem::path& out, int compression_level) {
  if (tracks.odometry.empty()) throw DataError(tracks.source + ": no odometry samples");
  CheckIncreasing(tracks.odometry, tracks.source, "odometry", true);
  CheckIncreasing(tracks.actions, tracks.source, "command", false);
  CheckIncreasing(tracks.groundtruth, tracks.source, "ground-truth", true);
  const double begin = tracks.odometry.t.front(), end = tracks.odometry.t.back();
  // The ground truth's angles: yaw and roll go all the way round (a camera's roll about its
  // optical axis too); pitch stays within [-pi/2, pi/2] and is interpolated as it is.
  std::vector<int> gt_angles;
  for (size_t c = 3; c < tracks.groundtruth_columns.size(); ++c) {
    if (tracks.groundtruth_columns[c] == "yaw" || tracks.groundtruth_columns[c] == "roll") gt_angles.push_back(int(c));
  }

  ImportSummary summary;
  std::optional<FlightWriter> writer;
  Frame f;
  double first_frame = NAN, last_frame = NAN;
  double previous = -INFINITY;
  while (frames.Next(f)) {
    const double t = f.timestamp + offset_s;
    if (std::isnan(first_frame)) first_frame = t;
    last_frame = t;
    if (t <= previous) {
      throw DataError(
          fmt::format("{}: frame {} time {:.6f} s does not increase", frames.label(), f.index, f.timestamp));
    }
    previous = t;
    if (t < begin) {
      ++summary.before;
      continue;
    }
    if (t > end) {
      ++summary.after;
      continue;
    }
    if (!writer) {
      FlightWriter::Options o;
      o.height = f.rgb.rows;
      o.width = f.rgb.cols;
      o.action_names = tracks.action_names.empty() ? std::vector<std::string>{kNoCommandsAction} : tracks.action_names;
      o.groundtruth_columns = tracks.groundtruth_columns;
      o.compression_level = compression_level;
      writer.emplace(out, o);
      summary.first_s = t;
    }
    const Eigen::VectorXf odometry = Interpolate(tracks.odometry, t, {3}, tracks.odometry_resets);
    const Eigen::VectorXf action = tracks.actions.empty() ? Eigen::VectorXf::Zero(1) : Hold(tracks.actions, t);
    const Eigen::VectorXf gt =
        tracks.groundtruth.empty() ? Eigen::VectorXf() : Interpolate(tracks.groundtruth, t, gt_angles, {});
    writer->Append(f.rgb.ptr<uint8_t>(), t, action.data(), odometry.data(), gt.size() > 0 ? gt.data() : nullptr);
    summary.last_s = t;
    ++summary.frames;
  }
  if (!writer) {
    throw DataError(
        fmt::format("{} (frames at {:.3f} ... {:.3f} s with --offset {:g}) and {} (odometry at {:.3f} ... {:.3f} s) do "
                    "not overlap; "
                    "choose --offset so that they do",
                    frames.label(), first_frame, last_frame, offset_s, tracks.source, begin, end));
  }
  for (const double r : tracks.odometry_resets) summary.resets += r > summary.first_s && r <= summary.last_s ? 1 : 0;
  writer->Finish();
  return summary;
}

}  // namespace lslam
