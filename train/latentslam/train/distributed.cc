#include "latentslam/train/distributed.h"

#include <fmt/format.h>
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <charconv>
#include <csignal>

#include "latentslam/util/errors.h"

namespace lslam::train {

namespace {

// A whole decimal integer in [lo, hi], or a ConfigError naming the variable.
int EnvInteger(const char* name, const char* text, long lo, long hi) {
  const std::string s = text;
  long value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || value < lo || value > hi) {
    throw ConfigError(fmt::format("{}: expected an integer in [{}, {}], got '{}'", name, lo, hi, s));
  }
  return int(value);
}

}  // namespace

std::string World::name() const { return fmt::format("rank {}/{}", rank, size); }

World WorldFromEnvironment(const Environment& env) {
  World w;
  const char* rank = env("RANK");
  const char* size = env("WORLD_SIZE");
  if (rank == nullptr && size == nullptr) return w;
  const auto need = [&](const char* name) {
    const char* v = env(name);
    if (v == nullptr || *v == '\0') {
      throw ConfigError(fmt::format(
          "{}: not set; a distributed run (RANK or WORLD_SIZE set, as torchrun does) needs RANK, WORLD_SIZE, "
          "MASTER_ADDR and MASTER_PORT",
          name));
    }
    return v;
  };
  w.size = EnvInteger("WORLD_SIZE", need("WORLD_SIZE"), 1, 65536);
  w.rank = EnvInteger("RANK", need("RANK"), 0, 65535);
  if (w.rank >= w.size) {
    throw ConfigError(fmt::format("RANK: {} is not below WORLD_SIZE {}", w.rank, w.size));
  }
  if (const char* local = env("LOCAL_RANK"); local != nullptr) w.local_rank = EnvInteger("LOCAL_RANK", local, 0, 65535);
  if (const char* local = env("LOCAL_WORLD_SIZE"); local != nullptr) {
    w.local_size = EnvInteger("LOCAL_WORLD_SIZE", local, 1, w.size);
  }
  if (!w.distributed()) return w;
  w.master_addr = need("MASTER_ADDR");
  w.master_port = EnvInteger("MASTER_PORT", need("MASTER_PORT"), 1, 65535);
  if (const char* agent = env("TORCHELASTIC_USE_AGENT_STORE"); agent != nullptr && std::string(agent) == "True") {
    const char* restarts = env("TORCHELASTIC_RESTART_COUNT");
    w.agent_store_prefix = fmt::format("/worker/attempt_{}", restarts != nullptr ? restarts : "0");
  }
  return w;
}

void CheckGlobalBatch(int batch_size, const World& w) {
  if (batch_size % w.size != 0) {
    throw ConfigError(fmt::format(
        "train.batch_size: {} (the global batch) is not divisible by WORLD_SIZE {}; each rank takes an equal "
        "share, so use a multiple of {}",
        batch_size, w.size, w.size));
  }
}

Shard ShardOf(int64_t rows, const World& w) { return {rows * w.rank / w.size, rows * (w.rank + 1) / w.size}; }

std::vector<std::vector<size_t>> PlanBuckets(const std::vector<int64_t>& bytes, int64_t max_bytes) {
  std::vector<std::vector<size_t>> buckets;
  int64_t filled = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    if (buckets.empty() || filled + bytes[i] > max_bytes) {
      buckets.emplace_back();
      filled = 0;
    }
    buckets.back().push_back(i);
    filled += bytes[i];
  }
  return buckets;
}

namespace {

// The tensors flattened into one buffer, and copied back from it.
torch::Tensor Flatten(const std::vector<torch::Tensor>& tensors, const std::vector<size_t>& pick) {
  std::vector<torch::Tensor> flat;
  for (size_t i : pick) flat.push_back(tensors[i].reshape(-1));
  return torch::cat(flat);
}

void Unflatten(const torch::Tensor& buffer, const std::vector<torch::Tensor>& tensors,
               const std::vector<size_t>& pick) {
  torch::NoGradGuard no_grad;
  int64_t offset = 0;
  for (size_t i : pick) {
    const int64_t n = tensors[i].numel();
    tensors[i].copy_(buffer.narrow(0, offset, n).view(tensors[i].sizes()));  // any memory format
    offset += n;
  }
}

std::vector<int64_t> Bytes(const std::vector<torch::Tensor>& tensors) {
  std::vector<int64_t> bytes;
  for (const auto& t : tensors) bytes.push_back(t.numel() * int64_t(t.element_size()));
  return bytes;
}

}  // namespace

// The c10d objects: the TCPStore (torchrun's agent store, or one hosted by rank 0) and the Gloo
// process group over it.
class Communicator::Group {
 public:
  Group(const World& w, std::chrono::milliseconds timeout) : world_(w), timeout_(timeout) {
    // A rank that dies closes its sockets. Writing to one must fail with EPIPE, which Gloo throws
    // and Failure below names, not kill this rank with SIGPIPE (exit 141, no message), as it does
    // by default; Python, torchrun's home, ignores SIGPIPE from its start.
    std::signal(SIGPIPE, SIG_IGN);
    try {
      c10d::TCPStoreOptions o;
      o.port = uint16_t(w.master_port);
      o.isServer = w.agent_store_prefix.empty() && w.rank == 0;
      o.numWorkers = size_t(w.size);
      o.waitWorkers = w.agent_store_prefix.empty();
      o.multiTenant = true;
      o.timeout = timeout;
      c10::intrusive_ptr<c10d::Store> store = c10::make_intrusive<c10d::TCPStore>(w.master_addr, o);
      if (!w.agent_store_prefix.empty()) store = c10::make_intrusive<c10d::PrefixStore>(w.agent_store_prefix, store);
      store = c10::make_intrusive<c10d::PrefixStore>("latentslam/", store);
      auto options = c10d::ProcessGroupGloo::Options::create(timeout);
      // As in PyTorch: GLOO_SOCKET_IFNAME picks the network interface, else the hostname's address.
      const char* ifname = std::getenv("GLOO_SOCKET_IFNAME");
      options->devices.push_back(ifname != nullptr && *ifname != '\0'
                                     ? c10d::ProcessGroupGloo::createDeviceForInterface(ifname)
                                     : c10d::ProcessGroupGloo::createDefaultDevice());
      group_ = c10::make_intrusive<c10d::ProcessGroupGloo>(store, w.rank, w.size, options);
    } catch (const c10::Error& e) {
      throw Failure("joining the process group at " + Endpoint(), e.what_without_backtrace());
    } catch (const std::exception& e) {
      throw Failure("joining the process group at " + Endpoint(), e.what());
    }
  }

  enum Op { kBroadcast, kAverage, kSum };

  // `op` over the tensors (rank 0's values, or the mean over the ranks), in flat buckets.
  void Bucketed(const std::vector<torch::Tensor>& tensors, Op op, Traffic& traffic) {
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& bucket : PlanBuckets(Bytes(tensors), kBucketBytes)) {
      std::vector<torch::Tensor> buffer = {Flatten(tensors, bucket).detach()};
      Collective(buffer, op);
      if (op == kAverage) buffer[0].div_(world_.size);
      Unflatten(buffer[0], tensors, bucket);
      traffic.bytes += buffer[0].numel() * int64_t(buffer[0].element_size());
      ++traffic.calls;
    }
    traffic.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  // `op` over a few numbers (kBroadcast or kSum).
  template <class T>
  std::vector<T> Values(const std::vector<T>& values, Op op) {
    std::vector<torch::Tensor> buffer = {torch::tensor(values, c10::CppTypeToScalarType<T>::value)};
    Collective(buffer, op);
    return {buffer[0].data_ptr<T>(), buffer[0].data_ptr<T>() + buffer[0].numel()};
  }

 private:
  // Runs one collective to completion; a failure or a timeout becomes one clear line.
  void Collective(std::vector<torch::Tensor>& buffer, Op op) {
    static constexpr const char* kWhat[] = {"broadcasting from rank 0", "averaging the gradients",
                                            "summing over the ranks"};
    try {
      (op == kBroadcast ? group_->broadcast(buffer) : group_->allreduce(buffer))->wait(timeout_);
    } catch (const c10::Error& e) {
      throw Failure(kWhat[op], e.what_without_backtrace());
    } catch (const std::exception& e) {
      throw Failure(kWhat[op], e.what());
    }
  }

  std::string Endpoint() const { return fmt::format("{}:{}", world_.master_addr, world_.master_port); }
  std::runtime_error Failure(const std::string& what, const std::string& cause) const {
    return std::runtime_error(fmt::format(
        "{}: distributed training stopped while {}: {} (another rank has stopped or is unreachable; "
        "timeout {} s)",
        world_.name(), what, FirstLine(cause), std::chrono::duration_cast<std::chrono::seconds>(timeout_).count()));
  }

  World world_;
  std::chrono::milliseconds timeout_;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group_;
};

Communicator::Communicator(const World& world, std::chrono::milliseconds timeout) : world_(world) {
  if (world.distributed()) group_ = std::make_unique<Group>(world, timeout);
}

Communicator::~Communicator() = default;

void Communicator::Broadcast(const std::vector<torch::Tensor>& tensors) {
  if (group_) group_->Bucketed(tensors, Group::kBroadcast, traffic_);
}

std::vector<int64_t> Communicator::BroadcastValues(const std::vector<int64_t>& values) {
  return group_ ? group_->Values(values, Group::kBroadcast) : values;
}

void Communicator::AverageGradients(const std::vector<torch::Tensor>& parameters, std::vector<double>& scalars) {
  if (!group_) return;
  std::vector<torch::Tensor> grads;
  for (const auto& p : parameters) {
    // An unused parameter has no gradient; zeros keep every rank's buffers the same shape.
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad());
  }
  grads.push_back(torch::tensor(std::vector<float>(scalars.begin(), scalars.end())));
  group_->Bucketed(grads, Group::kAverage, traffic_);
  for (size_t i = 0; i < scalars.size(); ++i) scalars[i] = grads.back()[int64_t(i)].item<double>();
}

std::vector<double> Communicator::Sum(const std::vector<double>& values) {
  return group_ ? group_->Values(values, Group::kSum) : values;
}

}  // namespace lslam::train
