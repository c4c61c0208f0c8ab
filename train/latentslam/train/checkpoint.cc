#include "latentslam/train/checkpoint.h"

#include <ATen/CPUGeneratorImpl.h>

#include <sstream>

#include "latentslam/util/atomic_file.h"
#include "latentslam/util/errors.h"

namespace lslam::train {

std::filesystem::path CheckpointPath(const std::filesystem::path& run_dir) {
  return run_dir / "checkpoints" / "checkpoint.pt";
}

void SaveCheckpoint(const std::filesystem::path& path, StateSpaceModel& model,
                    torch::optim::Adam& optimizer, const Progress& p, const std::string& config_json) {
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
  // from its destructor when the disk is full, which aborts the process.
  std::ostringstream bytes;
  archive.save_to(bytes);
  WriteFileAtomically(path, bytes.str());
}

Progress LoadCheckpoint(const std::filesystem::path& path, StateSpaceModel& model,
                        torch::optim::Adam* optimizer, std::string* config_json) {
  if (!std::filesystem::exists(path)) throw DataError(path.string() + ": no checkpoint here");
  torch::serialize::InputArchive archive, model_archive, optimizer_archive;
  Progress p;
  try {
    archive.load_from(path.string());
    archive.read("model", model_archive);
    model->load(model_archive);
    if (optimizer != nullptr) {
      archive.read("optimizer", optimizer_archive);
      optimizer->load(optimizer_archive);
    }
    torch::Tensor progress, rng;
    archive.read("progress", progress);
    archive.read("rng", rng);
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    generator.set_state(rng);
    p = {progress[0].item<int64_t>(), progress[1].item<int64_t>(), progress[2].item<int64_t>()};
    if (config_json != nullptr) {
      c10::IValue v;
      archive.read("config", v);
      *config_json = v.toStringRef();
    }
  } catch (const c10::Error& e) {
    throw DataError(path.string() + ": not a usable checkpoint (" + e.what_without_backtrace() + ")");
  } catch (const std::exception& e) {  // e.g. a libtorch archive without the entry
    throw DataError(path.string() + ": not a usable checkpoint (" + e.what() + ")");
  }
  return p;
}

std::string ReadCheckpointConfig(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw DataError(path.string() + ": no checkpoint here");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path.string());
    c10::IValue v;
    archive.read("config", v);
    return v.toStringRef();
  } catch (const c10::Error& e) {
    throw DataError(path.string() + ": not a usable checkpoint (" + e.what_without_backtrace() + ")");
  } catch (const std::exception& e) {  // e.g. a libtorch archive without the entry
    throw DataError(path.string() + ": not a usable checkpoint (" + e.what() + ")");
  }
}

}  // namespace lslam::train
