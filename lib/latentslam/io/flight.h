// Flight files, format v1 (docs/flight-format.md): one HDF5 file per recorded or synthetic
// flight, frames read lazily, everything validated on open.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace lslam {

inline constexpr const char* kFlightFormatName = "lslam-flight";
inline constexpr int kFlightFormatVersion = 1;
// Bounds checked on open, before anything is allocated for the frames: a side of at most 4096
// pixels and at most 10 million frames (about 12 days at 10 frames/s).
inline constexpr unsigned long long kMaxFrameSide = 4096;
inline constexpr unsigned long long kMaxFrames = 10'000'000;
inline constexpr unsigned long long kMaxActions = 64;  // action columns (commands per frame)

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A flight recorded without commands (a public dataset) has one action column of zeros with
// this name; readers treat it as no commands.
inline constexpr const char* kNoCommandsAction = "none";

// Column names used when a writer is not told otherwise.
std::vector<std::string> DefaultActionNames();         // yaw, pitch, roll, thrust
std::vector<std::string> OdometryColumns();            // x, y, z, yaw
std::vector<std::string> DefaultGroundTruthColumns();  // x, y, z, yaw, roll, pitch

// Everything of a flight except its frames: a few numbers per frame, held in memory.
struct FlightTracks {
  std::vector<double> timestamps;                // [N] seconds, strictly increasing
  std::vector<std::string> action_names;         // [A]
  RowMatrixXf actions;                           // [N, A]
  RowMatrixXf odometry;                          // [N, 4]: x, y, z (m), yaw (rad)
  std::vector<std::string> groundtruth_columns;  // empty when the flight has no ground truth
  RowMatrixXf groundtruth;                       // [N, G], G >= 4, or 0 x 0
  bool has_groundtruth() const { return groundtruth.rows() > 0; }
};

// Whether the flight carries commands (not only the kNoCommandsAction column).
inline bool HasCommands(const FlightTracks& t) {
  return !(t.action_names.size() == 1 && t.action_names[0] == kNoCommandsAction);
}

// Opens a flight and checks everything later stages rely on (see docs/flight-format.md);
// throws DataError with "<file>: <dataset>: <problem>" otherwise. Frames stay on disk and are
// read on demand. One reader may be used from several threads at once; several processes may
// read the same file at once.
class FlightReader {
 public:
  // kIfUnchecksummed: a file without HDF5's metadata checksums is first read whole in a child
  // process (io/flight_trial_read.h), so that damage which crashes or hangs libhdf5 becomes a
  // DataError (a trial read); kSkip opens it directly (what that child does).
  enum class TrialRead { kIfUnchecksummed, kSkip };
  explicit FlightReader(const std::filesystem::path& path, TrialRead trial_read = TrialRead::kIfUnchecksummed);
  ~FlightReader();
  FlightReader(FlightReader&&) noexcept;
  FlightReader& operator=(FlightReader&&) noexcept;

  const std::filesystem::path& path() const;
  size_t size() const;  // number of frames, N >= 1
  int height() const;
  int width() const;
  size_t frame_bytes() const { return size_t(height()) * size_t(width()) * 3; }
  const FlightTracks& tracks() const;

  // Copies frames [first, first + count) into `rgb` (count * frame_bytes() bytes, RGB,
  // row-major, frame after frame). Throws DataError if the range is outside the flight or the
  // data cannot be read.
  void ReadFrames(size_t first, size_t count, uint8_t* rgb) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One line for logs: "<file>: N frames WxH, A actions (names), ground truth yes/no, T s".
std::string Summarize(const FlightReader& flight);

// Writes a flight frame by frame. The file appears at `path` only when Finish() succeeds
// (written under a temporary name, then renamed); a writer destroyed without Finish() removes
// its temporary file.
class FlightWriter {
 public:
  struct Options {
    int height = 0;
    int width = 0;
    std::vector<std::string> action_names = DefaultActionNames();
    std::vector<std::string> groundtruth_columns;  // empty: the flight has no ground truth
    int compression_level = 4;                     // deflate, 0 (off) ... 9
  };

  FlightWriter(const std::filesystem::path& path, Options options);
  ~FlightWriter();
  FlightWriter(const FlightWriter&) = delete;
  FlightWriter& operator=(const FlightWriter&) = delete;

  // `rgb` holds height * width * 3 bytes; `action` action_names.size() values; `odometry` 4;
  // `groundtruth` groundtruth_columns.size() values (nullptr when there is no ground truth).
  void Append(const uint8_t* rgb, double timestamp, const float* action, const float* odometry,
              const float* groundtruth = nullptr);
  size_t size() const;
  void Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lslam
