// lslam-ros against a real roscore (on loopback, its own port) and a real bag (the tiny lab
// flight's frames and odometry, written by python3-rosbag through tools/ros/flight_to_bag.py and
// played by `rosbag play`); a real subscriber in this process checks what the node publishes,
// and the node's map must be the map lslam-run makes of the same frames. Everything started is
// stopped.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>
#include <std_srvs/Trigger.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <thread>

#include <geometry_msgs/PoseStamped.h>
#include <nlohmann/json.hpp>
#include <visualization_msgs/MarkerArray.h>

#include "flight_fixtures.h"
#include "lab_fixture.h"
#include "latentslam/io/flight.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

// Starts `command` in the background with its output in `log`; returns its pid.
pid_t Spawn(const std::string& command, const fs::path& log) {
  const auto r = testing::RunCommand("bash -c '" + command + " > " + log.string() + " 2>&1 & echo $!'");
  return pid_t(std::stol(r.output));
}

bool Running(pid_t pid) { return ::kill(pid, 0) == 0; }

// Sends `sig` and waits up to `seconds` for the process to end; true when it did.
bool Stop(pid_t pid, int sig, double seconds) {
  ::kill(pid, sig);
  for (int i = 0; i < int(seconds * 20) && Running(pid); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return !Running(pid);
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(RosNodeTest, MapsABagPlayedThroughRoscoreLikeLslamRun) {
  if (testing::PythonWithH5py().empty()) GTEST_SKIP() << "Debian's python3 with h5py is not installed";
  const fs::path dir = testing::TestDir("ros-node");
  const int port = 20000 + int(::getpid() % 20000);
  const std::string master = "http://127.0.0.1:" + std::to_string(port);
  ::setenv("ROS_MASTER_URI", master.c_str(), 1);
  ::setenv("ROS_IP", "127.0.0.1", 1);
  ::setenv("ROS_HOME", dir.c_str(), 1);
  ::setenv("ROS_LOG_DIR", (dir / "log").c_str(), 1);
  const pid_t core = Spawn("exec roscore -p " + std::to_string(port), dir / "roscore.log");
  int argc = 1;
  char name[] = "ros_node_test";
  char* argv[] = {name, nullptr};
  ::ros::init(argc, argv, "lslam_test", ::ros::init_options::NoSigintHandler | ::ros::init_options::AnonymousName);
  for (int i = 0; i < 200 && !::ros::master::check(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(::ros::master::check()) << Read(dir / "roscore.log");

  const fs::path flight = testing::TinyLabFlight();
  const FlightReader f(flight);
  const auto bag = testing::RunCommand(testing::PythonWithH5py() + " " + LSLAM_SOURCE_DIR + "/tools/ros/flight_to_bag.py " +
                                       flight.string() + " " + (dir / "tiny.bag").string());
  ASSERT_EQ(bag.status, 0) << bag.output;

  ::ros::NodeHandle nh;
  int poses = 0;
  size_t marked = 0;
  auto pose_sub = nh.subscribe<geometry_msgs::PoseStamped>("/lslam/pose", 1000, [&](const geometry_msgs::PoseStampedConstPtr& m) {
    EXPECT_EQ(m->header.frame_id, "map");
    ++poses;
  });
  auto marker_sub = nh.subscribe<visualization_msgs::MarkerArray>(
      "/lslam/map_markers", 10, [&](const visualization_msgs::MarkerArrayConstPtr& m) {
        ASSERT_EQ(m->markers.size(), 3u);
        EXPECT_EQ(m->markers[0].ns, "experiences");
        marked = m->markers[0].points.size();
      });
  const pid_t node = Spawn("exec " + App("ros") + " _image_topic:=/camera/image_raw _odom_topic:=/odom _view_cells:=template "
                           "_experience_map/closure_gate_m:=2.5 _out:=" + (dir / "node").string(), dir / "node.log");
  ASSERT_TRUE(::ros::service::waitForService("/lslam/save_map", 20000)) << Read(dir / "node.log");

  // Spins this process's subscribers until `done` or `seconds` pass (a loaded machine is slow).
  const auto spin_until = [](const std::function<bool()>& done, double seconds) {
    for (int i = 0; i < int(seconds * 20) && !done(); ++i) {
      ::ros::spinOnce();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  };
  // --wait-for-subscribers: publishing starts once the node is connected to both topics (on a
  // loaded machine the first image was otherwise sent before the connection was up).
  const auto play = testing::RunCommand("timeout 120 rosbag play -q --wait-for-subscribers -r 4 " + (dir / "tiny.bag").string());
  EXPECT_EQ(play.status, 0) << play.output;
  spin_until([&] { return poses >= int(f.size()); }, 30);
  std_srvs::Trigger save;
  ASSERT_TRUE(::ros::service::call("/lslam/save_map", save));
  EXPECT_TRUE(save.response.success) << save.response.message;
  // "<out>/map.json: N experiences"; the service publishes the markers of that map too.
  const size_t colon = save.response.message.rfind(": ");
  ASSERT_NE(colon, std::string::npos) << save.response.message;
  const size_t saved = std::stoul(save.response.message.substr(colon + 2));
  spin_until([&] { return marked == saved; }, 10);
  EXPECT_TRUE(Stop(node, SIGINT, 20)) << Read(dir / "node.log");
  ::ros::shutdown();
  EXPECT_TRUE(Stop(core, SIGINT, 20));

  // The same frames through lslam-run.
  const auto run = testing::RunCommand(App("run") + " --log-level warn --view-cells template --flight " + flight.string() +
                                       " --set experience_map.closure_gate_m=2.5 --out " + (dir / "run").string());
  ASSERT_EQ(run.status, 0) << run.output;
  const Json by_node = Json::parse(Read(dir / "node/summary.json")), by_run = Json::parse(Read(dir / "run/summary.json"));
  EXPECT_EQ(by_node["frames"], f.size()) << Read(dir / "node.log");
  // The private parameter reached the config, as --set does.
  EXPECT_EQ(Json::parse(Read(dir / "node/config.json"))["experience_map"]["closure_gate_m"], 2.5);
  EXPECT_EQ(by_node["sync"]["unpaired_images"], 0);
  EXPECT_EQ(by_node["sync"]["stale_images"], 0);
  for (const char* k : {"view_cells", "experiences", "links", "loop_closures"}) EXPECT_EQ(by_node[k], by_run[k]) << k;
  EXPECT_EQ(poses, int(f.size())) << "a pose per frame";
  EXPECT_EQ(marked, by_node["experiences"].get<size_t>()) << "the last markers show every experience";
}

}  // namespace
}  // namespace lslam
