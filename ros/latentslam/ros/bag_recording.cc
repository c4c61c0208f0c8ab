#include "latentslam/ros/bag_recording.h"

#include <fmt/format.h>
#include <ros/serialization.h>
#include <std_msgs/Header.h>

#include <functional>
#include <set>

#include "latentslam/ros/conversions.h"
#include "latentslam/util/errors.h"

namespace lslam::ros1 {

namespace {

constexpr const char* kImage = "sensor_msgs/Image";
constexpr const char* kCompressed = "sensor_msgs/CompressedImage";
constexpr const char* kOdometry = "nav_msgs/Odometry";
constexpr const char* kPose = "geometry_msgs/PoseStamped";

template <class M>
M Decode(const uint8_t* data, size_t size, const std::string& where) {
  M m;
  try {
    ros::serialization::IStream s(const_cast<uint8_t*>(data), uint32_t(size));
    ros::serialization::deserialize(s, m);
  } catch (const std::exception& e) {
    throw DataError(where + ": a message cannot be decoded (" + e.what() + ")");
  }
  return m;
}

template <class M>
const char* Md5() {
  return ros::message_traits::MD5Sum<M>::value();
}

double Seconds(const ros::Time& t, const ros::Time& t0) { return (t - t0).toSec(); }

// The connections of `topic`, all of one of `types`; ConfigError naming `flag` otherwise.
struct Topic {
  std::set<uint32_t> ids;
  std::string type;
  uint64_t messages = 0;
};
Topic FindTopic(const RosBagFile& bag, const std::string& topic, const char* flag,
                const std::vector<std::string>& types) {
  std::string list;
  for (const auto& t : types) list += (list.empty() ? "" : " or ") + t;
  if (topic.empty()) {
    throw ConfigError(fmt::format("{}: not given; the bag's topics: {} ({} wanted)", flag, DescribeTopics(bag), list));
  }
  Topic out;
  for (const auto& [id, c] : bag.connections()) {
    if (c.topic != topic) continue;
    if (std::find(types.begin(), types.end(), c.type) == types.end() || (!out.type.empty() && out.type != c.type)) {
      throw DataError(fmt::format("{}: {} ({}) holds {}, not {}", bag.path().string(), topic, flag, c.type, list));
    }
    const std::string expected = c.type == kImage        ? Md5<sensor_msgs::Image>()
                                 : c.type == kCompressed ? Md5<sensor_msgs::CompressedImage>()
                                 : c.type == kOdometry   ? Md5<nav_msgs::Odometry>()
                                                         : Md5<geometry_msgs::PoseStamped>();
    if (c.md5sum != expected && c.md5sum != "*") {
      throw DataError(fmt::format("{}: {}: its {} definition (md5sum {}) is not this build's ({})", bag.path().string(),
                                  topic, c.type, c.md5sum, expected));
    }
    out.type = c.type;
    out.ids.insert(id);
    out.messages += c.messages;
  }
  if (out.ids.empty()) {
    throw DataError(fmt::format("{}: {} ({}) is not in the bag; its topics: {}", bag.path().string(), topic, flag,
                                DescribeTopics(bag)));
  }
  return out;
}

// x, y, z, yaw and the header stamp of an odometry-like message.
std::pair<Eigen::Vector4f, ros::Time> PoseOf(const Topic& t, const uint8_t* data, size_t size,
                                             const std::string& where) {
  if (t.type == kOdometry) {
    const auto m = Decode<nav_msgs::Odometry>(data, size, where);
    return {OdometryPose(m), m.header.stamp};
  }
  const auto m = Decode<geometry_msgs::PoseStamped>(data, size, where);
  return {XyzYaw(m.pose), m.header.stamp};
}

// An image's stamp without decoding its pixels: both image types start with their
// std_msgs/Header, so the serialised message begins with the serialised header.
ros::Time ImageStamp(const uint8_t* data, size_t size, const std::string& where) {
  return Decode<std_msgs::Header>(data, size, where).stamp;
}

// The image messages, decoded one by one as the importer asks for them.
class BagImageSource final : public FrameSource {
 public:
  BagImageSource(const RosBagFile& bag, Topic topic, std::string name, ros::Time t0, double rate)
      : bag_(bag), cursor_(bag_), topic_(std::move(topic)), name_(std::move(name)), t0_(t0), rate_(rate) {}

  bool Next(Frame& f) override {
    uint32_t conn = 0;
    uint64_t time_ns = 0;
    const uint8_t* data = nullptr;
    size_t size = 0;
    while (cursor_.Next(conn, time_ns, data, size)) {
      if (topic_.ids.count(conn) == 0) continue;
      const std::string where = bag_.path().string() + ": " + name_;
      ros::Time stamp;
      if (topic_.type == kImage) {
        const auto m = Decode<sensor_msgs::Image>(data, size, where);
        f.rgb = ImageToRgb(m, name_);
        stamp = m.header.stamp;
      } else {
        const auto m = Decode<sensor_msgs::CompressedImage>(data, size, where);
        f.rgb = CompressedToRgb(m, name_);
        stamp = m.header.stamp;
      }
      f.index = index_++;
      f.timestamp = Seconds(stamp, t0_);
      f.odometry.reset();
      f.velocity.reset();
      f.groundtruth.reset();
      f.action.clear();
      return true;
    }
    return false;
  }
  double frame_rate_hz() const override { return rate_; }
  int64_t frame_count() const override { return int64_t(topic_.messages); }
  std::string label() const override {
    return fmt::format("bag {} {} ({}, {} messages)", bag_.path().string(), name_, topic_.type, topic_.messages);
  }

 private:
  RosBagFile bag_;
  RosBagFile::Cursor cursor_;
  Topic topic_;
  std::string name_;
  ros::Time t0_;
  double rate_;
  int64_t index_ = 0;
};

}  // namespace

std::string DescribeTopics(const RosBagFile& bag) {
  std::map<std::string, std::pair<std::string, uint64_t>> topics;
  for (const auto& [id, c] : bag.connections()) {
    auto& t = topics[c.topic];
    t.first = c.type;
    t.second += c.messages;
  }
  std::string out;
  for (const auto& [name, t] : topics)
    out += fmt::format("{}{} ({}, {} messages)", out.empty() ? "" : ", ", name, t.first, t.second);
  return out.empty() ? "none" : out;
}

namespace {

// Calls `visit(data, size)` for every message of `topic`, in file order.
void ForEachMessage(const RosBagFile& bag, const Topic& topic,
                    const std::function<void(const uint8_t*, size_t)>& visit) {
  RosBagFile::Cursor cursor(bag);
  uint32_t conn = 0;
  uint64_t time_ns = 0;
  const uint8_t* data = nullptr;
  size_t size = 0;
  while (cursor.Next(conn, time_ns, data, size)) {
    if (topic.ids.count(conn) != 0) visit(data, size);
  }
}

// The first and last image stamps, and the image count's rate over them.
struct Span {
  ros::Time first, last;
  double rate = 10;
};
Span ImageSpan(const RosBagFile& bag, const Topic& image, const std::string& name) {
  Span s;
  bool any = false;
  ForEachMessage(bag, image, [&](const uint8_t* data, size_t size) {
    const ros::Time t = ImageStamp(data, size, bag.path().string() + ": " + name);
    if (!any) s.first = t;
    s.last = t, any = true;
  });
  if (!any) throw DataError(bag.path().string() + ": " + name + ": no messages");
  const double span = Seconds(s.last, s.first);
  if (image.messages > 1 && span > 0) s.rate = double(image.messages - 1) / span;
  return s;
}

// The poses of an odometry-like topic, times in seconds since `t0`: x, y, z, yaw.
void ReadPoses(const RosBagFile& bag, const Topic& topic, const std::string& name, ros::Time t0, TimedSeries& out) {
  std::vector<std::pair<double, Eigen::Vector4f>> poses;
  ForEachMessage(bag, topic, [&](const uint8_t* data, size_t size) {
    const auto [pose, stamp] = PoseOf(topic, data, size, bag.path().string() + ": " + name);
    poses.emplace_back(Seconds(stamp, t0), pose);
  });
  if (poses.empty()) throw DataError(bag.path().string() + ": " + name + ": no messages");
  out.values.resize(long(poses.size()), 4);
  for (size_t i = 0; i < poses.size(); ++i) {
    out.t.push_back(poses[i].first);
    out.values.row(long(i)) = poses[i].second.transpose();
  }
}

}  // namespace

std::unique_ptr<FrameSource> OpenBagImages(const std::filesystem::path& path, const std::string& topic) {
  const RosBagFile bag(path);
  const Topic image = FindTopic(bag, topic, "--image-topic", {kImage, kCompressed});
  const Span span = ImageSpan(bag, image, topic);
  return std::make_unique<BagImageSource>(bag, image, topic, span.first, span.rate);
}

BagRecording OpenBagRecording(const std::filesystem::path& path, const BagTopics& topics) {
  const RosBagFile bag(path);
  const Topic image = FindTopic(bag, topics.image, "--image-topic", {kImage, kCompressed});
  const Topic odometry = FindTopic(bag, topics.odometry, "--odom-topic", {kOdometry, kPose});
  const Span span = ImageSpan(bag, image, topics.image);
  BagRecording r;
  r.tracks.source = path.string() + " (" + topics.odometry + ")";
  ReadPoses(bag, odometry, topics.odometry, span.first, r.tracks.odometry);
  if (!topics.groundtruth.empty()) {
    const Topic gt = FindTopic(bag, topics.groundtruth, "--groundtruth-topic", {kOdometry, kPose});
    r.tracks.groundtruth_columns = {"x", "y", "z", "yaw"};
    ReadPoses(bag, gt, topics.groundtruth, span.first, r.tracks.groundtruth);
  }
  r.frames = std::make_unique<BagImageSource>(bag, image, topics.image, span.first, span.rate);
  return r;
}

}  // namespace lslam::ros1
