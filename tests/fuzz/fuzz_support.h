// Shared by the libFuzzer targets: the fuzzed bytes as a file (the readers take paths, as the
// apps do), and the rules every target checks. A reader given bad bytes may throw the error type
// it documents (DataError for files, ConfigError for configs) and nothing else: any other
// exception, a crash, a leak or undefined behaviour is a finding. Its message must be what the
// apps promise: one line of printable text (no raw bytes from the file).
#pragma once

#include <unistd.h>

#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace lslam::fuzz {

inline void CheckMessage(const std::exception& e) {
  for (const char c : std::string(e.what())) {
    if (!std::isprint(static_cast<unsigned char>(c))) {
      std::fprintf(stderr, "error message is not one printable line: %s\n", e.what());
      std::abort();
    }
  }
}

// A per-process file holding `data`, rewritten on each call.
inline std::string AsFile(const uint8_t* data, size_t size, const char* suffix) {
  const std::string path = "/tmp/lslam-fuzz-" + std::to_string(::getpid()) + suffix;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

}  // namespace lslam::fuzz
