#include "latentslam/io/run_manifest.h"

#include <fstream>

#include "latentslam/util/checksum.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {
Json Entry(const fs::path& file) {
  return {{"bytes", fs::file_size(file)}, {"fnv1a64", FileChecksum(file)}};
}
}  // namespace

Json RunManifest(const fs::path& dir, const std::vector<std::string>& files) {
  Json m = Json::object();
  for (const auto& f : files) m[f] = Entry(dir / f);
  return m;
}

void CheckRunFolder(const fs::path& dir) {
  const fs::path summary_path = dir / "summary.json";
  std::ifstream in(summary_path);
  if (!in) {
    throw DataError(dir.string() + ": no summary.json: not a finished lslam-run output (the run was stopped "
                                   "before it finished writing, or this is another folder)");
  }
  const Json summary = Json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!summary.is_object()) throw DataError(summary_path.string() + ": not a JSON object");
  if (!summary.contains("files") || !summary["files"].is_object()) {
    throw DataError(summary_path.string() + ": files: missing (written by an older lslam-run: run it again)");
  }
  for (const auto& [name, want] : summary["files"].items()) {
    const fs::path file = dir / name;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw DataError(file.string() + ": missing, but summary.json lists it");
    if (Entry(file) != want) {
      throw DataError(file.string() + ": is not the file summary.json lists (another run's, or changed since): "
                                      "the folder does not hold one run");
    }
  }
}

}  // namespace lslam
