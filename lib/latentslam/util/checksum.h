// FNV-1a 64 (Fowler, Noll, Vo), the checksum of model weights and of the files of a run folder:
// it detects damage (flipped bits, truncation, a file from another run), not tampering.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace lslam {

class Fnv1a64 {
 public:
  Fnv1a64& Add(const void* data, size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) hash_ = (hash_ ^ p[i]) * 1099511628211ull;
    return *this;
  }
  std::string hex() const;  // 16 lower-case hex digits

 private:
  uint64_t hash_ = 14695981039346656037ull;  // the offset basis
};

// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), as TFRecord and TensorBoard event files
// frame their records (io/event_file.h). Crc32c("123456789") is 0xE3069283.
uint32_t Crc32c(const void* data, size_t bytes);

// The checksum of a file's bytes; throws std::runtime_error naming it when it cannot be read.
std::string FileChecksum(const std::filesystem::path& path);

}  // namespace lslam
