// Data-parallel training across processes on PyTorch's own engine: a c10d process group with the
// Gloo backend, whose rendezvous is the TCPStore that torchrun sets up (docs/training.md,
// "Distributed"). Only distributed.cc sees the c10d and Gloo headers.
#pragma once

#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace lslam::train {

// Where this process stands in a launch.
struct World {
  int rank = 0;
  int size = 1;
  int local_rank = 0;
  int local_size = 1;  // processes on this machine (LOCAL_WORLD_SIZE)
  std::string master_addr;
  int master_port = 0;
  // When torchrun's agent hosts the store (TORCHELASTIC_USE_AGENT_STORE=True), every rank joins
  // it as a client under this prefix, as Python's env:// rendezvous does; otherwise rank 0 hosts.
  std::string agent_store_prefix;

  bool distributed() const { return size > 1; }
  bool writer() const { return rank == 0; }  // only rank 0 writes files
  std::string name() const;                  // "rank 1/2"
};

using Environment = std::function<const char*(const char*)>;

// The launch from torchrun's variables: RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE,
// MASTER_ADDR, MASTER_PORT
// and TORCHELASTIC_USE_AGENT_STORE / TORCHELASTIC_RESTART_COUNT. Neither RANK nor WORLD_SIZE
// set: one process, as without torchrun. Throws ConfigError naming the variable when the launch
// is incomplete or inconsistent (a missing MASTER_PORT, RANK >= WORLD_SIZE, ...).
World WorldFromEnvironment(const Environment& env = [](const char* name) { return std::getenv(name); });

// Throws ConfigError when the global train.batch_size does not split evenly over the ranks.
void CheckGlobalBatch(int batch_size, const World& world);

// Rank r's rows [begin, end) of a global batch of `rows`: the ranks' shards are consecutive and
// cover it, so the ranks together compute exactly the single-process batch.
struct Shard {
  int64_t begin = 0, end = 0;
  int64_t size() const { return end - begin; }
};
Shard ShardOf(int64_t rows, const World& world);

// Consecutive tensors grouped into buckets of at most `max_bytes` each (a larger tensor gets a
// bucket of its own), so a step all-reduces a few flat buffers instead of one per tensor.
std::vector<std::vector<size_t>> PlanBuckets(const std::vector<int64_t>& bytes, int64_t max_bytes);

// The process group of one training run. With a world of one process every call is a no-op,
// so the trainer has one code path. A collective that fails (a rank died, or no answer within
// the timeout) throws std::runtime_error naming this rank, the operation and the cause.
class Communicator {
 public:
  Communicator(const World& world, std::chrono::milliseconds timeout);
  ~Communicator();
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;

  const World& world() const { return world_; }

  // Rank 0's values into every rank's tensors (in place).
  void Broadcast(const std::vector<torch::Tensor>& tensors);
  // Rank 0's integers, for every rank to compare with its own.
  std::vector<int64_t> BroadcastValues(const std::vector<int64_t>& values);
  // The gradients (of `parameters`) averaged over the ranks in place, in buckets; `scalars`
  // (the step's losses) are averaged in the last bucket, so they cost no extra call.
  void AverageGradients(const std::vector<torch::Tensor>& parameters, std::vector<double>& scalars);
  // Element-wise sums over the ranks.
  std::vector<double> Sum(const std::vector<double>& values);

  // Traffic since the last ResetTraffic: bytes all-reduced and seconds inside collectives.
  struct Traffic {
    int64_t bytes = 0;
    int64_t calls = 0;
    double seconds = 0;
  };
  const Traffic& traffic() const { return traffic_; }
  void ResetTraffic() { traffic_ = {}; }

  static constexpr int64_t kBucketBytes = 8 << 20;

 private:
  class Group;
  World world_;
  std::unique_ptr<Group> group_;  // null for one process
  Traffic traffic_;
};

}  // namespace lslam::train
