#include "latentslam/io/run_manifest.h"

#include <unistd.h>

#include <cerrno>
#include <fstream>

#include "latentslam/util/atomic_file.h"
#include "latentslam/util/checksum.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/stop_signal.h"
#include "latentslam/util/utf8.h"

namespace lslam {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {
Json Entry(const fs::path& file) { return {{"bytes", fs::file_size(file)}, {"fnv1a64", FileChecksum(file)}}; }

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
    throw DataError(dir.string() +
                    ": no summary.json: not a finished lslam-run output (the run was stopped "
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
      throw DataError(file.string() +
                      ": is not the file summary.json lists (another run's, or changed since): "
                      "the folder does not hold one run");
    }
  }
}

std::string TracksChecksum(const FlightTracks& t) {
  Fnv1a64 h;
  const auto add_size = [&](uint64_t n) { h.Add(&n, sizeof n); };
  const auto add_matrix = [&](const RowMatrixXf& m) {
    add_size(uint64_t(m.rows()));
    add_size(uint64_t(m.cols()));
    h.Add(m.data(), size_t(m.size()) * sizeof(float));
  };
  const auto add_names = [&](const std::vector<std::string>& names) {
    add_size(names.size());
    for (const auto& n : names) {
      add_size(n.size());
      h.Add(n.data(), n.size());
    }
  };
  add_size(t.timestamps.size());
  h.Add(t.timestamps.data(), t.timestamps.size() * sizeof(double));
  add_names(t.action_names);
  add_matrix(t.actions);
  add_matrix(t.odometry);
  add_names(t.groundtruth_columns);
  add_matrix(t.groundtruth);
  return h.hex();
}

Json FlightIdentity(const fs::path& path, const FlightTracks& tracks) {
  return {{"path", path.string()}, {"frames", tracks.timestamps.size()}, {"tracks_fnv1a64", TracksChecksum(tracks)}};
}

void CheckRunFlight(const fs::path& run_dir, const Json& summary, const FlightReader& flight) {
  const std::string where = (run_dir / "summary.json").string();
  const std::string given = flight.path().string() + " (tracks fnv1a64 " + TracksChecksum(flight.tracks()) + ")";
  const Json mapped = summary.is_object() ? summary.value("flight", Json()) : Json();
  if (!mapped.is_object() || !mapped.value("tracks_fnv1a64", Json()).is_string()) {
    throw DataError(where +
                    ": flight: missing: the run did not map a flight file (or was written by an older "
                    "lslam-run), so it cannot be scored against " +
                    flight.path().string());
  }
  if (mapped["tracks_fnv1a64"] != TracksChecksum(flight.tracks())) {
    const std::string path = mapped.value("path", Json()).is_string() ? mapped["path"].get<std::string>() : "?";
    throw DataError(where + ": flight: the run mapped " + Printable(path, 200) + " (tracks fnv1a64 " +
                    Printable(mapped["tracks_fnv1a64"].get<std::string>(), 40) + "), not " + given +
                    ": another flight");
  }
}

StagedOutputs::StagedOutputs(fs::path dir) : dir_(std::move(dir)) {
  // The folders this creates, outermost first, to remove them again when nothing is committed.
  std::vector<fs::path> missing;
  for (fs::path p = fs::absolute(dir_); !p.empty() && !fs::exists(p); p = p.parent_path())
    missing.insert(missing.begin(), p);
  fs::create_directories(dir_);
  RemoveStaleStaging(dir_);
  made_ = missing;
  staging_ = dir_ / (kStagingPrefix + std::to_string(::getpid()));
}

StagedOutputs::~StagedOutputs() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (committed_) return;
  // Innermost first; fs::remove leaves a folder that is not empty.
  for (auto it = made_.rbegin(); it != made_.rend(); ++it) fs::remove(*it, ec);
}

fs::path StagedOutputs::Stage(const std::string& name) {
  const fs::path p = staging_ / name;
  fs::create_directories(p.parent_path());
  names_.push_back(name);
  return p;
}

void StagedOutputs::Write(const std::string& name, const std::string& contents) {
  WriteFileAtomically(Stage(name), contents);
}

void StagedOutputs::ExitIfStoppedTwice() {
  if (SecondStopSignal() == 0) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
  // The streamed files' temporaries first: a folder this made is only removed once it is empty.
  RemoveTemporariesNow();
  if (!committed_) {
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) fs::remove(*it, ec);
  }
  ExitAfterSecondStop();
}

void StagedOutputs::CheckTargets(const std::vector<std::string>& also) const {
  for (const auto* names : {&names_, &also}) {
    for (const auto& name : *names) {
      std::error_code ec;
      if (fs::is_directory(dir_ / name, ec)) {
        throw std::runtime_error((dir_ / name).string() +
                                 ": is a folder: cannot write this output over it (nothing was written)");
      }
    }
  }
}

void StagedOutputs::Commit() {
  CheckTargets();
  for (const auto& name : names_) {
    const fs::path to = dir_ / name;
    fs::create_directories(to.parent_path());
    std::error_code ec;
    fs::rename(staging_ / name, to, ec);
    if (ec) throw std::runtime_error(to.string() + ": cannot rename into place: " + ec.message());
  }
  committed_ = true;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

int RemoveStaleStaging(const fs::path& dir) { return RemoveEntriesOfDeadWriters(dir, kStagingNamePattern, 1); }

}  // namespace lslam
