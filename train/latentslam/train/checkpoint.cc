#include "latentslam/train/checkpoint.h"

#include <ATen/CPUGeneratorImpl.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <string_view>

#include "latentslam/util/atomic_file.h"
#include "latentslam/util/checksum.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/utf8.h"

namespace lslam::train {
namespace {

// The file: this line, whose 16 x are the FNV-1a 64 of the rest, then the libtorch archive.
constexpr std::string_view kHeader = "lslam-checkpoint 1 fnv1a64 xxxxxxxxxxxxxxxx\n";
constexpr size_t kChecksumAt = kHeader.size() - 17;

// Runs `read` on the archive of the checkpoint at `path` once its checksum is verified; every
// failure is a DataError naming the file.
void ReadCheckpoint(const std::filesystem::path& path,
                    const std::function<void(torch::serialize::InputArchive&)>& read) {
  if (!std::filesystem::exists(path)) throw DataError(path.string() + ": no checkpoint here");
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) throw DataError(path.string() + ": cannot be read");
  }
  if (bytes.compare(0, 4, "PK\x03\x04") == 0) {
    throw DataError(path.string() + ": not a usable checkpoint (no checksum: written by an lslam-train from before " +
                    "checkpoints carried one, so it cannot be verified)");
  }
  if (bytes.size() < kHeader.size() || bytes.compare(0, kChecksumAt, kHeader.substr(0, kChecksumAt)) != 0 ||
      bytes[kHeader.size() - 1] != '\n') {
    throw DataError(path.string() + ": not a usable checkpoint (it does not start with \"lslam-checkpoint 1\")");
  }
  const std::string said = bytes.substr(kChecksumAt, 16);
  const std::string checksum = Fnv1a64().Add(bytes.data() + kHeader.size(), bytes.size() - kHeader.size()).hex();
  if (checksum != said) {
    throw DataError(path.string() + ": the checkpoint's checksum is " + checksum + " but it says " + Printable(said) +
                    ": the file is damaged (resume from a good copy, or train again)");
  }
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(bytes.data() + kHeader.size(), bytes.size() - kHeader.size());
    read(archive);
  } catch (const DataError&) {
    throw;
  } catch (const c10::Error& e) {
    throw DataError(path.string() + ": not a usable checkpoint (" + FirstLine(e.what_without_backtrace()) + ")");
  } catch (const std::exception& e) {  // e.g. a libtorch archive without the entry
    throw DataError(path.string() + ": not a usable checkpoint (" + FirstLine(e.what()) + ")");
  }
}

}  // namespace

std::filesystem::path CheckpointPath(const std::filesystem::path& run_dir) {
  return run_dir / "checkpoints" / "checkpoint.pt";
}

void SaveCheckpoint(const std::filesystem::path& path, StateSpaceModel& model, torch::optim::Adam& optimizer,
                    const Progress& p, const std::string& config_json) {
  torch::serialize::OutputArchive archive, model_archive, optimizer_archive;
  model->save(model_archive);
  optimizer.save(optimizer_archive);
  archive.write("model", model_archive);
  archive.write("optimizer", optimizer_archive);
  archive.write("progress", torch::tensor({p.step, p.epoch, p.batch}, torch::kInt64));
  archive.write("rng", at::detail::getDefaultCPUGenerator().get_state());
  archive.write("config", c10::IValue(config_json));
  std::filesystem::create_directories(path.parent_path());
  // Serialised in memory, then written by WriteFileAtomically: libtorch's own file writer throws
  // from its destructor when the disk is full, which aborts the process. Room for the weights and
  // Adam's two moments is reserved, so that the buffer is not copied as it grows.
  int64_t values = 0;
  for (const auto& t : model->parameters()) values += t.numel();
  std::string bytes(kHeader);
  bytes.reserve(kHeader.size() + size_t(values) * 12 + (1 << 20) + config_json.size());
  archive.save_to([&bytes](const void* data, size_t size) {
    bytes.append(static_cast<const char*>(data), size);
    return size;
  });
  const std::string checksum = Fnv1a64().Add(bytes.data() + kHeader.size(), bytes.size() - kHeader.size()).hex();
  bytes.replace(kChecksumAt, 16, checksum);
  WriteFileAtomically(path, bytes);
}

Progress LoadCheckpoint(const std::filesystem::path& path, StateSpaceModel& model, torch::optim::Adam* optimizer,
                        std::string* config_json) {
  Progress p;
  ReadCheckpoint(path, [&](torch::serialize::InputArchive& archive) {
    torch::serialize::InputArchive model_archive, optimizer_archive;
    torch::Tensor progress, rng;
    archive.read("progress", progress);
    if (progress.scalar_type() != torch::kInt64 || progress.numel() != 3) {
      throw DataError(path.string() + ": progress: not 3 integers (step, epoch, batch)");
    }
    progress = progress.contiguous();
    p = {progress[0].item<int64_t>(), progress[1].item<int64_t>(), progress[2].item<int64_t>()};
    const auto check = [&](const char* name, int64_t v, int64_t max) {
      if (v < 0 || v > max) {
        throw DataError(path.string() + ": progress: " + name + " " + std::to_string(v) + " is out of range [0, " +
                        std::to_string(max) + "]");
      }
    };
    check("step", p.step, kMaxProgressSteps);
    check("epoch", p.epoch, kMaxProgressEpochs);
    check("batch", p.batch, kMaxProgressSteps);
    archive.read("model", model_archive);
    model->load(model_archive);
    if (optimizer != nullptr) {
      archive.read("optimizer", optimizer_archive);
      optimizer->load(optimizer_archive);
    }
    archive.read("rng", rng);
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    generator.set_state(rng);
    if (config_json != nullptr) {
      c10::IValue v;
      archive.read("config", v);
      *config_json = v.toStringRef();
    }
  });
  return p;
}

std::string ReadCheckpointConfig(const std::filesystem::path& path) {
  std::string config;
  ReadCheckpoint(path, [&](torch::serialize::InputArchive& archive) {
    c10::IValue v;
    archive.read("config", v);
    config = v.toStringRef();
  });
  return config;
}

}  // namespace lslam::train
