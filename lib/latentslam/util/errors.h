// Error kinds shared by every latentslam tool, and the process exit code each maps to.
#pragma once

#include <stdexcept>
#include <string>

namespace lslam {

// Exit codes of every lslam-* app (documented in README.md).
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,  // anything else: a bug, an I/O failure writing outputs, ...
  kExitUsage = 2,    // bad command line or bad config
  kExitBadData = 3,  // an input file (flight, model, video, ...) is missing or malformed
};

// A config file, a --set override or a command-line value is wrong. The message names the
// origin (file or --set) and the key path.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An input data file is unusable. The message names the file, the dataset or field, and the
// problem.
class DataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The first non-empty line of a library's message (libtorch's carry backtraces, TorchScript's
// start with a newline), for one-line errors.
inline std::string FirstLine(const std::string& what) {
  const size_t start = what.find_first_not_of("\n ");
  if (start == std::string::npos) return "no detail";
  return what.substr(start, what.find('\n', start) - start);
}

}  // namespace lslam
