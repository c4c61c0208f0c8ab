#include "app.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>

#include "latentslam/util/errors.h"
#include "latentslam/util/utf8.h"

namespace lslam::app {

namespace {

void AddFlagOptions(CLI::App& app, CommonFlags& flags, int default_threads) {
  app.add_option("--config", flags.config, "JSON config file (defaults apply to missing keys)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", flags.sets, "override a config value: key.path=value (repeatable)")
      ->allow_extra_args(false)
      ->take_all();
  app.add_option("--threads", flags.threads,
                 default_threads == 0 ? "compute threads (default: every core)" : "compute threads")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  app.add_option("--log-level", flags.log_level, "trace, debug, info, warn, error, off")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_flag("--check", flags.check, "validate the config and every input, print the resolved config, write nothing");
}

}  // namespace

void AddCommonFlags(CLI::App& app, CommonFlags& flags, int default_threads) {
  flags.threads = default_threads;
  AddFlagOptions(app, flags, default_threads);
}

CLI::App* AddSubcommand(CLI::App& app, CommonFlags& flags, const std::string& name, const std::string& description) {
  CLI::App* sub = app.add_subcommand(name, description);
  AddFlagOptions(*sub, flags, flags.threads);
  return sub;
}

int Main(CLI::App& app, int argc, char** argv, const CommonFlags& flags, const std::function<int()>& body) {
  const std::string name = app.get_name();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line: CLI11's message quotes the argument as given (a newline, invalid UTF-8).
    std::cerr << name << ": error: " << Printable(e.what(), 300) << " (run " << name << " --help for usage)\n";
    return kExitUsage;
  }
  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern("[%H:%M:%S.%e] %^%l%$ %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(flags.log_level));

  const auto fail = [&](int code, const char* what) {
    std::cerr << name << ": error: " << what << "\n";
    return code;
  };
  try {
    return body();
  } catch (const ConfigError& e) {
    return fail(kExitUsage, e.what());
  } catch (const DataError& e) {
    return fail(kExitBadData, e.what());
  } catch (const std::exception& e) {
    return fail(kExitFailure, e.what());
  } catch (...) {  // a library's own exception type (HDF5's is not a std::exception)
    return fail(kExitFailure, "an unexpected error that is not a std::exception");
  }
}

bool CheckOnly(const CommonFlags& flags, const nlohmann::json& resolved) {
  if (flags.check) PrintConfig(resolved.dump(2));
  return flags.check;
}

void PrintConfig(const std::string& json_text) {
  std::fwrite(json_text.data(), 1, json_text.size(), stdout);
  std::fputc('\n', stdout);
}

}  // namespace lslam::app
