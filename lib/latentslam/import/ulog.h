// PX4 ULog files, the flight controller's own log (PX4 user guide, "ULog File Format"): a
// 16-byte header ("ULog" magic, version, start time), a definitions section (flag bits, message
// formats, info and parameters) and a data section (subscriptions, data messages, dropouts,
// logged strings, sync markers, and data appended after the end). The whole file is validated on
// open; topics are then read as columns of numbers.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace lslam {

class ULogFile {
 public:
  // Reads and checks the whole file. Throws DataError "<file>: <problem>" for a wrong magic, a
  // message that runs past the end (a truncated log), an incompatible flag this reader does not
  // know, a malformed format, or a data message for an id no subscription defined.
  explicit ULogFile(const std::filesystem::path& path);
  ~ULogFile();
  ULogFile(ULogFile&&) noexcept;
  ULogFile& operator=(ULogFile&&) noexcept;

  const std::filesystem::path& path() const;
  int version() const;
  uint64_t start_us() const;  // the header's timestamp (microseconds since boot)
  int dropouts() const;       // dropout messages (the logger lost data)
  double dropout_ms() const;  // their total duration
  // Info messages whose value is text (sys_name, ver_hw, ...).
  const std::map<std::string, std::string>& info() const;

  // Subscribed topics with data, as "name" for instance 0 and "name/K" for instance K > 0.
  std::vector<std::string> topics() const;
  bool has(const std::string& topic) const;
  size_t count(const std::string& topic) const;  // data messages
  // Whether the topic's format has a field (a scalar name, or "name[i]" of an array field).
  bool has_field(const std::string& topic, const std::string& field) const;

  // Every message of `topic` in file order: its `timestamp` field (microseconds) and the named
  // fields as numbers. DataError naming the file, topic and field when one is missing.
  struct Series {
    std::vector<uint64_t> timestamp_us;
    std::vector<std::vector<double>> columns;  // [field][message]
  };
  Series Read(const std::string& topic, const std::vector<std::string>& fields) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lslam
