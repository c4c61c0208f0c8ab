// ROS 1 bag files, format 2.0 (ROS wiki, "Bags/Format/2.0"), read directly: the version line,
// the bag header, connections, and message records inside chunks stored plainly or compressed
// with bz2 or lz4. The messages' bytes are handed out as they are; decoding them is the ROS
// side's (ros/latentslam/ros/bag_recording.h). Written here because Debian's librosbag-dev does
// not compile on bookworm (docs/import.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace lslam {

class RosBagFile {
 public:
  struct Connection {
    uint32_t id = 0;
    std::string topic, type, md5sum;
    uint64_t messages = 0;  // from the chunk infos of the index
  };

  // Reads the version line, the bag header and the index (connections, chunk infos). Throws
  // DataError "<file>: <problem>" for another format or version, an unindexed (unfinished)
  // bag, or a record that runs past the end.
  explicit RosBagFile(const std::filesystem::path& path);

  const std::filesystem::path& path() const { return path_; }
  const std::map<uint32_t, Connection>& connections() const { return connections_; }

  // The message records of the whole bag in file order, chunk by chunk.
  class Cursor {
   public:
    explicit Cursor(const RosBagFile& bag);
    // The next message: its connection, receive time (ns) and serialised bytes (valid until the
    // next call). False at the end.
    bool Next(uint32_t& connection, uint64_t& time_ns, const uint8_t*& data, size_t& size);

   private:
    const RosBagFile& bag_;
    std::ifstream in_;
    uint64_t offset_ = 0;         // of the next top-level record
    std::vector<uint8_t> chunk_;  // the current chunk, decompressed
    size_t in_chunk_ = 0;         // position in it
    std::string chunk_where_;     // "<file>: chunk at byte N", for messages
  };

 private:
  friend class Cursor;
  std::filesystem::path path_;
  uint64_t size_ = 0, index_pos_ = 0;
  std::map<uint32_t, Connection> connections_;
};

}  // namespace lslam
