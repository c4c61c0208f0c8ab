// The launch environment, shards and buckets, and a real two-rank Gloo process group (two
// threads of this process, each its own rank over loopback TCP).
#include "latentslam/train/distributed.h"

#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <thread>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam::train {
namespace {

Environment Env(const std::map<std::string, std::string>& vars) {
  return [vars](const char* name) -> const char* {
    const auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  };
}

TEST(DistributedTest, NoLaunchVariablesIsOneProcess) {
  const World w = WorldFromEnvironment(Env({}));
  EXPECT_FALSE(w.distributed());
  EXPECT_TRUE(w.writer());
  EXPECT_EQ(w.size, 1);
}

TEST(DistributedTest, ReadsTorchrunsVariables) {
  const World w = WorldFromEnvironment(Env({{"RANK", "3"},
                                            {"WORLD_SIZE", "4"},
                                            {"LOCAL_RANK", "1"},
                                            {"LOCAL_WORLD_SIZE", "2"},
                                            {"MASTER_ADDR", "10.0.0.7"},
                                            {"MASTER_PORT", "29400"},
                                            {"TORCHELASTIC_USE_AGENT_STORE", "True"},
                                            {"TORCHELASTIC_RESTART_COUNT", "2"}}));
  EXPECT_TRUE(w.distributed());
  EXPECT_FALSE(w.writer());
  EXPECT_EQ(w.rank, 3);
  EXPECT_EQ(w.size, 4);
  EXPECT_EQ(w.local_rank, 1);
  EXPECT_EQ(w.local_size, 2);
  EXPECT_EQ(w.master_addr, "10.0.0.7");
  EXPECT_EQ(w.master_port, 29400);
  EXPECT_EQ(w.agent_store_prefix, "/worker/attempt_2");
  EXPECT_EQ(w.name(), "rank 3/4");
  // Without torchrun's agent, rank 0 hosts the store itself.
  EXPECT_EQ(WorldFromEnvironment(Env({{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_ADDR", "h"}, {"MASTER_PORT", "1"}}))
                .agent_store_prefix,
            "");
}

TEST(DistributedTest, AnIncompleteOrInconsistentLaunchNamesTheVariable) {
  const std::map<std::string, std::string> good = {
      {"RANK", "1"}, {"WORLD_SIZE", "2"}, {"MASTER_ADDR", "127.0.0.1"}, {"MASTER_PORT", "29500"}};
  const auto expect_error = [&](const std::string& key, const char* value, const std::vector<std::string>& parts) {
    auto vars = good;
    if (value == nullptr) {
      vars.erase(key);
    } else {
      vars[key] = value;
    }
    try {
      WorldFromEnvironment(Env(vars));
      ADD_FAILURE() << key << " accepted";
    } catch (const ConfigError& e) {
      testing::ExpectOneLineWith(e.what(), parts);
    }
  };
  expect_error("MASTER_PORT", nullptr, {"MASTER_PORT: not set", "RANK, WORLD_SIZE, MASTER_ADDR and MASTER_PORT"});
  expect_error("MASTER_ADDR", "", {"MASTER_ADDR: not set"});
  expect_error("WORLD_SIZE", nullptr, {"WORLD_SIZE: not set"});
  expect_error("RANK", "2", {"RANK: 2 is not below WORLD_SIZE 2"});
  expect_error("RANK", "-1", {"RANK: expected an integer in [0, 65535], got '-1'"});
  expect_error("MASTER_PORT", "29500x", {"MASTER_PORT: expected an integer in [1, 65535], got '29500x'"});
  expect_error("MASTER_PORT", "70000", {"MASTER_PORT: expected an integer"});
  expect_error("WORLD_SIZE", "0", {"WORLD_SIZE: expected an integer in [1, 65536]"});
}

TEST(DistributedTest, TheGlobalBatchMustSplitEvenly) {
  World w;
  w.size = 4;
  EXPECT_NO_THROW(CheckGlobalBatch(32, w));
  try {
    CheckGlobalBatch(30, w);
    ADD_FAILURE() << "30 over 4 ranks accepted";
  } catch (const ConfigError& e) {
    testing::ExpectOneLineWith(e.what(), {"train.batch_size: 30", "not divisible by WORLD_SIZE 4"});
  }
}

TEST(DistributedTest, ShardsAreConsecutiveAndCoverTheBatch) {
  for (const int size : {1, 2, 3, 5}) {
    for (const int64_t rows : {0, 1, 7, 32}) {
      int64_t next = 0;
      for (int r = 0; r < size; ++r) {
        World w;
        w.rank = r, w.size = size;
        const Shard s = ShardOf(rows, w);
        EXPECT_EQ(s.begin, next) << rows << " rows, rank " << r << "/" << size;
        EXPECT_LE(s.size(), rows / size + 1);
        next = s.end;
      }
      EXPECT_EQ(next, rows);
    }
  }
}

TEST(DistributedTest, BucketsHoldConsecutiveTensorsUpToTheLimit) {
  const auto b = PlanBuckets({40, 30, 50, 200, 10, 10}, 100);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[0], (std::vector<size_t>{0, 1}));
  EXPECT_EQ(b[1], (std::vector<size_t>{2}));
  EXPECT_EQ(b[2], (std::vector<size_t>{3})) << "a tensor over the limit gets a bucket of its own";
  EXPECT_EQ(b[3], (std::vector<size_t>{4, 5}));
  EXPECT_TRUE(PlanBuckets({}, 100).empty());
}

TEST(DistributedTest, TwoRanksAverageBroadcastAndSumOverGloo) {
  const int port = testing::FreeTcpPort();
  std::vector<torch::Tensor> params(2), broadcast(2);
  std::vector<std::vector<double>> losses(2), sums(2);
  std::vector<std::vector<int64_t>> values(2);
  std::vector<Communicator::Traffic> traffic(2);
  const auto rank = [&](int r) {
    World w;
    w.rank = r, w.size = 2, w.master_addr = "127.0.0.1", w.master_port = port;
    Communicator comm(w, std::chrono::seconds(30));
    // A parameter whose gradient is 1 on rank 0 and 3 on rank 1, and one never used (no grad).
    auto p = torch::zeros({1000}, torch::requires_grad());
    auto unused = torch::zeros({3}, torch::requires_grad());
    (p * double(2 * r + 1)).sum().backward();
    losses[size_t(r)] = {10.0 * (r + 1), -1.0};
    comm.AverageGradients({p, unused}, losses[size_t(r)]);
    params[size_t(r)] = torch::cat({p.grad(), unused.grad()});
    broadcast[size_t(r)] = torch::full({5}, double(r + 7));
    comm.Broadcast({broadcast[size_t(r)]});
    sums[size_t(r)] = comm.Sum({double(r), 0.5});
    values[size_t(r)] = comm.BroadcastValues({int64_t(r) + 40, -5});
    traffic[size_t(r)] = comm.traffic();
  };
  std::thread other(rank, 1);
  rank(0);
  other.join();
  for (int r = 0; r < 2; ++r) {
    EXPECT_TRUE(params[size_t(r)].narrow(0, 0, 1000).eq(2.0).all().item<bool>()) << "rank " << r;
    EXPECT_TRUE(params[size_t(r)].narrow(0, 1000, 3).eq(0.0).all().item<bool>()) << "rank " << r;
    EXPECT_EQ(losses[size_t(r)], (std::vector<double>{15.0, -1.0}));
    EXPECT_TRUE(broadcast[size_t(r)].eq(7.0).all().item<bool>()) << "rank 0's values on rank " << r;
    EXPECT_EQ(sums[size_t(r)], (std::vector<double>{1.0, 1.0}));
    EXPECT_EQ(values[size_t(r)], (std::vector<int64_t>{40, -5}));
    // One bucket of gradients and losses (1003 + 2 floats) and one of the broadcast (5 floats).
    EXPECT_EQ(traffic[size_t(r)].bytes, (1005 + 5) * 4);
    EXPECT_EQ(traffic[size_t(r)].calls, 2);
  }
}

TEST(DistributedTest, ARankThatNeverComesIsAnErrorWithinTheTimeout) {
  World w;
  w.rank = 0, w.size = 2, w.master_addr = "127.0.0.1", w.master_port = testing::FreeTcpPort();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    Communicator comm(w, std::chrono::seconds(2));
    ADD_FAILURE() << "joined a world whose other rank never started";
  } catch (const std::runtime_error& e) {
    testing::ExpectOneLineWith(e.what(), {"rank 0/2: distributed training stopped while joining the process group at "
                                          "127.0.0.1:",
                                          "timeout 2 s"});
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
}

}  // namespace
}  // namespace lslam::train
