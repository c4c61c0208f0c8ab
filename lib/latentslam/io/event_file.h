// Training logs in TensorBoard's format: an event file of scalars and images that TensorBoard
// (or anything reading TFRecords of tensorflow.Event) shows, written without TensorFlow or a
// protobuf library.
//
// The file is a sequence of records, each: the data's length (uint64, little-endian), the masked
// CRC-32C of those 8 bytes (uint32), the data, the masked CRC-32C of the data (uint32); a masked
// CRC is ((crc >> 15) | (crc << 17)) + 0xa282ead8. The data is one tensorflow.Event message in
// protobuf's wire format (tensorflow/core/util/event.proto, summary.proto): wall_time (1,
// double), step (2, int64), file_version (3, "brain.Event:2" in the first record), summary (5:
// values of tag 1, simple_value 2 or image 4 {height 1, width 2, colorspace 3,
// encoded_image_string 4}), session_log (6: status 1, START = 1). docs/training.md says how
// to view them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace lslam {

class EventFileWriter {
 public:
  // Creates `dir`/events.out.tfevents.<unix seconds>.<host>.<pid> (TensorBoard's name, which it
  // finds under --logdir) and writes the file version, then a session START at `start_step`.
  // TensorBoard takes a run's first START as its beginning and every later one as a restart: it
  // drops the events it has seen at that step and beyond. So a training starts its file at step
  // 0, and a resumed one at the checkpoint's step + 1, which drops what the killed invocation
  // logged past the checkpoint, as metrics.jsonl drops those rows. Throws std::runtime_error
  // naming the file when it cannot be written.
  explicit EventFileWriter(const std::filesystem::path& dir, int64_t start_step = 0);

  void AddScalar(const std::string& tag, double value, int64_t step);
  // `png`: a whole PNG file's bytes (its size is read from the IHDR chunk); std::invalid_argument
  // when it is not a PNG.
  void AddPngImage(const std::string& tag, const std::string& png, int64_t step);

  const std::filesystem::path& path() const { return path_; }

 private:
  void WriteEvent(const std::string& fields_after_time, int64_t step);
  std::filesystem::path path_;
  std::ofstream out_;
};

}  // namespace lslam
