// The ROS node's intake driven directly with real messages, without a roscore: a receive thread
// that never waits for the mapper, queues bounded by stamp time, and every image accounted for.
#include "latentslam/ros/frame_intake.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include <boost/make_shared.hpp>

namespace lslam::ros1 {
namespace {

sensor_msgs::ImageConstPtr Image(double stamp, uint32_t seq, uint8_t value = 7) {
  auto m = boost::make_shared<sensor_msgs::Image>();
  m->header.stamp.fromSec(stamp);
  m->header.seq = seq;
  m->height = 2;
  m->width = 3;
  m->encoding = "rgb8";
  m->step = 9;
  m->data.assign(18, value);
  return m;
}

nav_msgs::OdometryConstPtr Odometry(double stamp, double x, uint32_t seq = 0) {
  auto m = boost::make_shared<nav_msgs::Odometry>();
  m->header.stamp.fromSec(stamp);
  m->header.seq = seq;
  m->pose.pose.position.x = x;
  m->pose.pose.orientation.w = 1;
  return m;
}

FrameIntakeOptions Options(double queue_s) {
  FrameIntakeOptions o;
  o.queue_s = queue_s;
  o.image_topic = "/camera";
  return o;
}

// 33 Hz images and 400 Hz odometry from one thread, as fast as it can send them (a bag played
// far faster than real time), while the mapper takes frames slowly: every image is mapped, each
// with the odometry of its own stamp (x = stamp), because the odometry is queued by time and not
// starved by the mapper.
TEST(FrameIntakeTest, MapsEveryImageOfAFastStreamWhileTheMapperIsSlow) {
  FrameIntake intake(Options(30.0));
  constexpr int kImages = 300;  // 10 s of stamps
  std::atomic<bool> sent{false};
  std::thread receiver([&] {
    for (int k = 0; k <= 4000; ++k) {  // odometry every 2.5 ms, an image with every 12th (30 ms)
      const double t = 1000 + k * 0.0025;
      intake.OnOdometry(Odometry(t, t - 1000));
      if (k % 12 == 0 && k / 12 < kImages) intake.OnImage(Image(t, uint32_t(k / 12 + 1)));
    }
    sent = true;
  });
  std::vector<Frame> mapped;
  while (!sent) {
    for (Frame& f : intake.Take(0.01)) mapped.push_back(std::move(f));
    std::this_thread::sleep_for(std::chrono::microseconds(500));  // the mapper's work
  }
  for (Frame& f : intake.Take(0)) mapped.push_back(std::move(f));  // the odometry runs past the last image
  receiver.join();
  const FrameIntakeStats s = intake.stats();
  ASSERT_EQ(mapped.size(), size_t(kImages));
  EXPECT_EQ(s.dropped_behind, 0);
  EXPECT_EQ(s.missed, 0);
  EXPECT_EQ(s.sync.unpaired, 0);
  for (size_t i = 0; i < mapped.size(); ++i) {
    ASSERT_TRUE(mapped[i].odometry);
    // The odometry at the image's own stamp (x = stamp - 1000, exact to float rounding).
    EXPECT_NEAR((*mapped[i].odometry)[0], mapped[i].timestamp - 1000, 1e-3) << i;
    EXPECT_EQ(mapped[i].rgb.cols, 3);
    if (i > 0) {
      EXPECT_GT(mapped[i].timestamp, mapped[i - 1].timestamp);
    }
  }
}

// Nothing is taken while 100 images at 100 Hz of stamps arrive: a queue of 0.205 s keeps the
// newest 21 of them, 1.00 ... 1.20 (0.995 ... 1.20 holds no other stamp 0.01 apart), and counts
// the 79 older ones.
TEST(FrameIntakeTest, DropsTheOldestImagesBeyondItsSpanAndCountsThem) {
  FrameIntake intake(Options(0.205));
  for (int i = 0; i < 100; ++i) intake.OnImage(Image(0.21 + i * 0.01, uint32_t(i + 1)));
  intake.OnOdometry(Odometry(2.0, 0));
  intake.OnOdometry(Odometry(0.0, 0));  // stale: counted, not used
  const std::vector<Frame> frames = intake.Flush();
  const FrameIntakeStats s = intake.stats();
  EXPECT_EQ(s.dropped_behind, 79);
  EXPECT_EQ(s.sync.images, 21);
  EXPECT_EQ(s.sync.stale_odometry, 1);
  // The odometry at 2.0 is 0.8 s from the newest image: none is near enough.
  EXPECT_TRUE(frames.empty());
  EXPECT_EQ(s.sync.unpaired, 21);
}

// Gaps in header.seq are messages the node never saw, counted per stream; a publisher that
// leaves seq at 0 is not counted as missing anything.
TEST(FrameIntakeTest, CountsGapsInEachStreamsSequenceAsMissed) {
  FrameIntake intake(Options(10));
  for (uint32_t seq : {5u, 6u, 9u, 10u, 20u}) intake.OnImage(Image(seq * 0.1, seq));
  for (uint32_t seq : {1u, 2u, 3u, 7u}) intake.OnOdometry(Odometry(seq * 0.1, 0, seq));
  EXPECT_EQ(intake.stats().missed, 2 + 9);
  EXPECT_EQ(intake.stats().missed_odometry, 3);
  FrameIntake unnumbered(Options(10));
  for (int i = 0; i < 5; ++i) {
    unnumbered.OnImage(Image(i * 0.1, 0));
    unnumbered.OnOdometry(Odometry(i * 0.1, 0));
  }
  EXPECT_EQ(unnumbered.stats().missed, 0);
  EXPECT_EQ(unnumbered.stats().missed_odometry, 0);
}

// An undecodable image and a command of the wrong size are dropped and counted; the frames
// around them are mapped, and a frame carries the last good command.
TEST(FrameIntakeTest, CountsUndecodableImagesAndWrongCommands) {
  FrameIntakeOptions o = Options(10);
  o.command_size = 2;
  FrameIntake intake(o);
  auto command = [](std::vector<float> v) {
    auto m = boost::make_shared<std_msgs::Float32MultiArray>();
    m->data = std::move(v);
    return m;
  };
  intake.OnCommand(command({1, 2}));
  intake.OnCommand(command({1, 2, 3}));
  auto broken = boost::make_shared<sensor_msgs::Image>(*Image(0.2, 2));
  broken->encoding = "yuv422";
  intake.OnImage(Image(0.1, 1));
  intake.OnImage(broken);
  intake.OnImage(Image(0.3, 3));
  for (int i = 0; i <= 4; ++i) intake.OnOdometry(Odometry(i * 0.1, i));
  const std::vector<Frame> frames = intake.Take(0);
  const FrameIntakeStats s = intake.stats();
  EXPECT_EQ(s.undecodable, 1);
  EXPECT_EQ(s.dropped_commands, 1);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].action, (std::vector<float>{1, 2}));
  EXPECT_FLOAT_EQ((*frames[1].odometry)[0], 3);
}

TEST(FrameIntakeTest, QueueLengthsHoldTheirSpanOfTheStream) {
  EXPECT_EQ(FrameIntake::QueueLength(2.0, 500), 1000u);
  EXPECT_EQ(FrameIntake::QueueLength(2.0, 60), 120u);
  EXPECT_EQ(FrameIntake::QueueLength(0.001, 1), 1u);
}

}  // namespace
}  // namespace lslam::ros1
