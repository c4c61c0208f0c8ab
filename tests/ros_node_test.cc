// lslam-ros against a real roscore (on loopback, its own port) and a real bag (the tiny lab
// flight's frames and odometry at 400 Hz, written by python3-rosbag through
// tools/ros/flight_to_bag.py and played by `rosbag play` ten times faster than real time: 100
// images and 4,000 odometry messages a second); a real subscriber in this process checks what the
// node publishes, and the node must map every frame, as lslam-run maps the same frames (with
// queues that hold the whole bag, so that no load can make it drop a message). Everything
// started is stopped. A real recording (TUM RGB-D, 320x240 frames through lslam-import) played
// fifteen times faster than real time is mapped whole too, and as lslam-run maps it.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>
#include <std_srvs/Trigger.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <thread>

#include <geometry_msgs/PoseStamped.h>
#include <visualization_msgs/MarkerArray.h>
#include <nlohmann/json.hpp>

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
  for (int i = 0; i < int(seconds * 20) && Running(pid); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return !Running(pid);
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// What a node must account for: nothing missed, dropped, stale or unpaired.
constexpr const char* kNothingLost[] = {"missed_images", "dropped_behind",  "unpaired_images",
                                        "stale_images",  "missed_odometry", "stale_odometry"};

// A bag of `t`'s frames with odometry at `odometry_hz` played with queues that hold all of it:
// the node's (~queue, in seconds of stamps, and the subscriber queues it sizes from ~odom_rate)
// and the player's outgoing ones (`rosbag play --queue`, 100 messages by default: 25 ms of 400 Hz
// odometry played at 10x). With them nothing can be dropped however loaded the machine is, so
// the map cannot depend on it; how far behind the node may fall is a benchmark's question.
struct Playback {
  explicit Playback(const FlightTracks& t, double odometry_hz)
      : span_s(t.timestamps.back() - t.timestamps.front() + 1),
        messages(size_t(std::ceil(span_s * odometry_hz)) + t.timestamps.size()) {}
  std::string NodeParameters() const {
    return " _queue:=" + std::to_string(span_s) + " _odom_rate:=" + std::to_string(double(messages) / span_s) + " ";
  }
  std::string Play(const fs::path& bag, int rate) const {
    return "timeout 120 rosbag play -q --wait-for-subscribers --queue " + std::to_string(messages) + " -r " +
           std::to_string(rate) + " " + bag.string();
  }
  double span_s;
  size_t messages;
};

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
  const auto bag =
      testing::RunCommand(testing::PythonWithH5py() + " " + LSLAM_SOURCE_DIR + "/tools/ros/flight_to_bag.py " +
                          flight.string() + " " + (dir / "tiny.bag").string() + " --odometry-rate 400");
  ASSERT_EQ(bag.status, 0) << bag.output;

  ::ros::NodeHandle nh;
  int poses = 0;
  size_t marked = 0;
  auto pose_sub =
      nh.subscribe<geometry_msgs::PoseStamped>("/lslam/pose", 1000, [&](const geometry_msgs::PoseStampedConstPtr& m) {
        EXPECT_EQ(m->header.frame_id, "map");
        ++poses;
      });
  auto marker_sub = nh.subscribe<visualization_msgs::MarkerArray>(
      "/lslam/map_markers", 10, [&](const visualization_msgs::MarkerArrayConstPtr& m) {
        ASSERT_EQ(m->markers.size(), 3u);
        EXPECT_EQ(m->markers[0].ns, "experiences");
        marked = m->markers[0].points.size();
      });
  const Playback playback(f.tracks(), 400);
  const pid_t node = Spawn("exec " + App("ros") +
                               " _image_topic:=/camera/image_raw _odom_topic:=/odom _view_cells:=template "
                               "_experience_map/closure_gate_m:=2.5" +
                               playback.NodeParameters() + "_out:=" + (dir / "node").string(),
                           dir / "node.log");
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
  const auto play = testing::RunCommand(playback.Play(dir / "tiny.bag", 10));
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
  // ROS's own command-line tools know the node's types (their Python message packages are
  // installed by tools/install-deps.sh; issue 26: "Unable to load type [std_srvs/Trigger]").
  const auto service = testing::RunCommand("timeout 60 rosservice call /lslam/save_map 2>&1");
  EXPECT_EQ(service.status, 0) << service.output;
  EXPECT_NE(service.output.find("success: True"), std::string::npos) << service.output;
  const auto echo = testing::RunCommand("timeout 60 rostopic echo -n 1 /lslam/map_markers/markers[0]/ns 2>&1");
  EXPECT_EQ(echo.status, 0) << echo.output;
  EXPECT_NE(echo.output.find("experiences"), std::string::npos) << echo.output;
  EXPECT_TRUE(Stop(node, SIGINT, 20)) << Read(dir / "node.log");
  // A queue that holds nothing is refused in one line naming the parameter.
  const auto bad = testing::RunCommand("timeout 60 " + App("ros") + " __name:=lslam_bad _queue:=0 2>&1");
  EXPECT_NE(bad.status, 0);
  ASSERT_FALSE(bad.output.empty());
  testing::ExpectOneLineWith(bad.output.substr(0, bad.output.size() - 1),
                             {"ROS parameter /lslam_bad/queue", "must be a positive number"});
  ::ros::shutdown();
  EXPECT_TRUE(Stop(core, SIGINT, 20));

  // The same frames through lslam-run.
  const auto run =
      testing::RunCommand(App("run") + " --log-level warn --view-cells template --flight " + flight.string() +
                          " --set experience_map.closure_gate_m=2.5 --out " + (dir / "run").string());
  ASSERT_EQ(run.status, 0) << run.output;
  const Json by_node = Json::parse(Read(dir / "node/summary.json")),
             by_run = Json::parse(Read(dir / "run/summary.json"));
  EXPECT_EQ(by_node["frames"], f.size()) << Read(dir / "node.log");
  // The private parameter reached the config, as --set does.
  EXPECT_EQ(Json::parse(Read(dir / "node/config.json"))["experience_map"]["closure_gate_m"], 2.5);
  for (const char* k : kNothingLost) {
    EXPECT_EQ(by_node["sync"][k], 0) << k << "\n" << Read(dir / "node.log");
  }
  EXPECT_EQ(by_node["sync"]["images"], f.size());
  for (const char* k : {"view_cells", "experiences", "links", "loop_closures"}) EXPECT_EQ(by_node[k], by_run[k]) << k;
  EXPECT_EQ(poses, int(f.size())) << "a pose per frame";
  EXPECT_EQ(marked, by_node["experiences"].get<size_t>()) << "the last markers show every experience";
}

// 241 real frames at 10 Hz and odometry at 100 Hz, played at 15x (150 images and 1,500
// odometry messages a second of wall time), with queues that hold the whole recording (Playback):
// every frame is mapped, as lslam-run maps it. (With the default queues, whether all 241 are
// mapped depends on the machine's load; docs/ros.md has the measured losses.)
TEST(RosNodeTest, MapsARealRecordingPlayedFifteenTimesFasterThanRealTime) {
  const std::string tum = testing::RealDataDir() + "/tum-fr1-rpy";
  LSLAM_SKIP_UNLESS_EXISTS(tum);
  if (testing::PythonWithH5py().empty()) GTEST_SKIP() << "Debian's python3 with h5py is not installed";
  const fs::path dir = testing::TestDir("ros-node-real");
  const std::string port = std::to_string(testing::FreeTcpPort());
  const std::string env = "ROS_MASTER_URI=http://127.0.0.1:" + port + " ROS_IP=127.0.0.1 ROS_HOME=" + dir.string() +
                          " ROS_LOG_DIR=" + (dir / "log").string() + " ";
  const auto import = testing::RunCommand(App("import") + " --log-level warn tum --root " + tum + " --out " +
                                          (dir / "tum.h5").string());
  ASSERT_EQ(import.status, 0) << import.output;
  const auto bag =
      testing::RunCommand(testing::PythonWithH5py() + " " + LSLAM_SOURCE_DIR + "/tools/ros/flight_to_bag.py " +
                          (dir / "tum.h5").string() + " " + (dir / "tum.bag").string() + " --odometry-rate 100");
  ASSERT_EQ(bag.status, 0) << bag.output;
  const pid_t core = Spawn(env + "exec roscore -p " + port, dir / "roscore.log");
  const auto up =
      testing::RunCommand(env + "timeout 60 bash -c 'until rosparam list > /dev/null 2>&1; do sleep 0.2; done'");
  ASSERT_EQ(up.status, 0) << Read(dir / "roscore.log");
  const Playback playback(FlightReader(dir / "tum.h5").tracks(), 100);
  const pid_t node = Spawn(env + "exec " + App("ros") + " _image_topic:=/camera/image_raw _odom_topic:=/odom" +
                               playback.NodeParameters() + "_out:=" + (dir / "node").string(),
                           dir / "node.log");
  const auto play = testing::RunCommand(env + playback.Play(dir / "tum.bag", 15));
  EXPECT_EQ(play.status, 0) << play.output;
  // The last images wait for odometry at or after them, or for queue seconds of later images:
  // at the end of a bag, for the stop, which maps what is left.
  EXPECT_TRUE(Stop(node, SIGINT, 60)) << Read(dir / "node.log");
  EXPECT_TRUE(Stop(core, SIGINT, 20));

  const auto run = testing::RunCommand(App("run") + " --log-level warn --flight " + (dir / "tum.h5").string() +
                                       " --out " + (dir / "run").string());
  ASSERT_EQ(run.status, 0) << run.output;
  const Json by_node = Json::parse(Read(dir / "node/summary.json")),
             by_run = Json::parse(Read(dir / "run/summary.json"));
  EXPECT_EQ(by_node["frames"], by_run["frames"]) << Read(dir / "node.log");
  for (const char* k : kNothingLost) {
    EXPECT_EQ(by_node["sync"][k], 0) << k << "\n" << Read(dir / "node.log");
  }
  for (const char* k : {"view_cells", "experiences", "links", "loop_closures"}) EXPECT_EQ(by_node[k], by_run[k]) << k;
}

}  // namespace
}  // namespace lslam
