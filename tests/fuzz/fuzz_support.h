// Shared by the libFuzzer targets: the fuzzed bytes as a file (the readers take paths, as the
// apps do), and the one rule every target checks. A reader given bad bytes may throw the error
// type it documents (DataError for files, ConfigError for configs) and nothing else: any other
// exception, a crash, a leak or undefined behaviour is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

namespace lslam::fuzz {

// A per-process file holding `data`, rewritten on each call.
inline std::string AsFile(const uint8_t* data, size_t size, const char* suffix) {
  const std::string path = "/tmp/lslam-fuzz-" + std::to_string(::getpid()) + suffix;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

}  // namespace lslam::fuzz
