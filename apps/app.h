// What every lslam-* app shares: the common flags, logging set-up, and turning errors into the
// documented exit codes. Wiring only; no algorithms here.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "latentslam/util/config.h"

namespace lslam::app {

// The largest frame number or count a flag takes (--max-frames, --first-frame): 2^53 - 1, exact
// as a JSON number, as seeds are. Larger is refused, not clamped.
inline constexpr long long kMaxFrameNumber = (1LL << 53) - 1;

struct CommonFlags {
  std::string config;              // --config FILE
  std::vector<std::string> sets;   // --set key.path=value (repeatable)
  int threads = 0;                 // --threads N (0: every core)
  std::string log_level = "info";  // --log-level
  bool check = false;              // --check: validate config and inputs, print, write nothing
};

// Adds --config, --set, --threads, --log-level and --check. `default_threads` is shown in the
// help (0 means every core).
void AddCommonFlags(CLI::App& app, CommonFlags& flags, int default_threads);
// A subcommand that takes the common flags too, into the same `flags`, so that they work before
// and after it (`lslam-import --check tum ...` and `lslam-import tum ... --check`). After
// AddCommonFlags.
CLI::App* AddSubcommand(CLI::App& app, CommonFlags& flags, const std::string& name, const std::string& description);

// Parses the command line, sets up logging, runs `body` and maps what it throws to an exit code:
// 0 ok, 2 usage or config error, 3 bad input data, 1 anything else. Messages go to stderr as one
// line "<app>: error: <message>".
int Main(CLI::App& app, int argc, char** argv, const CommonFlags& flags, const std::function<int()>& body);

// Prints the resolved config (JSON) on stdout; used by --check.
void PrintConfig(const std::string& json_text);

// --check's end, the same in every app: when flags.check, prints `resolved` (the fully resolved
// config) and returns true, and the app returns kExitOk having written nothing. Every app reads its
// config with config::Load (util/config.h) and ends --check here.
bool CheckOnly(const CommonFlags& flags, const nlohmann::json& resolved);
// The same for a config read by config::Load: prints it resolved, every field present.
template <class Config>
bool CheckOnly(const CommonFlags& flags, const Config& config) {
  return CheckOnly(flags, config::ToJson(config));
}

}  // namespace lslam::app
