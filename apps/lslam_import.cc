// lslam-import: real recordings in as flights (format v1). `px4`: a PX4 flight controller's
// ULog (odometry, commands, resets) with the camera from a video or an image folder, aligned by
// time; `euroc` and `tum`: public datasets in the EuRoC ASL and TUM RGB-D layouts; `bag`: a ROS 1
// bag's camera and odometry topics (where the ROS 1 message packages are installed); `frames`: a
// video or an image folder alone, a stretch of it, as unlabelled training data.
#include <spdlog/spdlog.h>

#include "app.h"
#include "latentslam/import/euroc_dataset.h"
#include "latentslam/import/flight_import.h"
#include "latentslam/import/px4_log.h"
#include "latentslam/import/tum_rgbd_dataset.h"
#include "latentslam/import/ulog.h"
#include "latentslam/source/capture_source.h"
#include "latentslam/source/image_folder_source.h"
#include "latentslam/util/errors.h"
#ifdef LSLAM_HAVE_ROS
#include "latentslam/ros/bag_recording.h"
#endif

namespace {

// Every subcommand's flags, as the command line gives them.
struct ImportFlags {
  std::string ulog, video, crop, images, out, actions = "auto";
  double offset = 0, fps = 10;
  int64_t first = 0, last = -1;
  bool list = false, crop_given = false;
  std::string root, camera = "cam0";
#ifdef LSLAM_HAVE_ROS
  std::string bag;
  lslam::ros1::BagTopics topics;
#endif
};

// Frames and tracks into the flight, with what was left out.
int Import(lslam::FrameSource& source, const lslam::TimedTracks& tracks, double offset_s, const std::string& out) {
  const lslam::ImportSummary s = lslam::ImportFlight(source, tracks, offset_s, out);
  if (s.before + s.after > 0)
    spdlog::warn("{} frames before and {} after the odometry were left out", s.before, s.after);
  spdlog::info("wrote {}: {} frames at {:.2f} ... {:.2f} s, {} odometry resets among them", out, s.frames, s.first_s,
               s.last_s, s.resets);
  return lslam::kExitOk;
}

#ifdef LSLAM_HAVE_ROS
int ImportBag(const ImportFlags& f, bool check) {
  lslam::ros1::BagRecording r = lslam::ros1::OpenBagRecording(f.bag, f.topics);
  spdlog::info("{}: {}; {} odometry samples", f.bag, r.frames->label(), r.tracks.odometry.t.size());
  return check ? lslam::kExitOk : Import(*r.frames, r.tracks, 0.0, f.out);
}
#endif

// EuRoC (`euroc`) or TUM RGB-D.
int ImportDataset(const ImportFlags& f, bool euroc, bool check) {
  const lslam::DatasetRecording d =
      euroc ? lslam::ReadEurocDataset(f.root, f.camera) : lslam::ReadTumRgbdDataset(f.root);
  spdlog::warn(
      "{}: no odometry in the dataset: the flight's odometry is its ground truth, so a map of it tests "
      "place recognition, not the correction of drift",
      f.root);
  const auto source = lslam::OpenImageListSource(f.root, d.images, d.times);
  return check ? lslam::kExitOk : Import(*source, d.tracks, 0.0, f.out);
}

// The frames of --video or --images, odometry and commands absent.
std::unique_ptr<lslam::FrameSource> OpenCamera(const ImportFlags& f) {
  const std::optional<cv::Rect> crop_rect = f.crop_given ? std::optional(lslam::ParseCrop(f.crop)) : std::nullopt;
  return !f.video.empty() ? lslam::OpenVideoSource(f.video, crop_rect, f.fps)
                          : lslam::OpenImageFolderSource(f.images, "", f.fps);
}

int ImportFrames(const ImportFlags& f, bool check) {
  if (int(!f.video.empty()) + int(!f.images.empty()) != 1) {
    throw lslam::ConfigError("frames: give exactly one of --video or --images");
  }
  const auto source = OpenCamera(f);
  if (check) return lslam::kExitOk;
  const lslam::ImportSummary s = lslam::ImportFrames(*source, f.first, f.last, f.out);
  spdlog::info("wrote {}: {} frames at {:.2f} ... {:.2f} s, no odometry and no commands (the `none` action)", f.out,
               s.frames, s.first_s, s.last_s);
  return lslam::kExitOk;
}

int ImportPx4(const ImportFlags& f, bool check) {
  const lslam::ULogFile log(f.ulog);
  if (f.list) {
    std::string text = fmt::format("{}: ULog version {}, {} dropouts ({:.0f} ms)\n", f.ulog, log.version(),
                                   log.dropouts(), log.dropout_ms());
    for (const auto& t : log.topics()) text += fmt::format("  {} ({} messages)\n", t, log.count(t));
    lslam::app::PrintConfig(text.substr(0, text.size() - 1));
    return lslam::kExitOk;
  }
#ifdef LSLAM_HAVE_ROS
  const bool from_bag = !f.bag.empty();
#else
  const bool from_bag = false;
#endif
  if (int(!f.video.empty()) + int(!f.images.empty()) + int(from_bag) != 1) {
    throw lslam::ConfigError("px4: give the camera as exactly one of --video, --images or --bag");
  }
  if (f.out.empty()) throw lslam::ConfigError("--out: required (the flight file to write)");
  const lslam::TimedTracks tracks = lslam::ReadPx4Tracks(log, f.actions);
  spdlog::info(
      "{}: {} odometry samples over {:.1f} s, {} resets; actions ({}) from {} commands; {} ground-truth "
      "samples; read from {}",
      f.ulog, tracks.odometry.t.size(), tracks.odometry.t.back(), tracks.odometry_resets.size(),
      fmt::join(tracks.action_names, ", "), tracks.actions.t.size(), tracks.groundtruth.t.size(), tracks.source);
  std::unique_ptr<lslam::FrameSource> source;
#ifdef LSLAM_HAVE_ROS
  if (from_bag) source = lslam::ros1::OpenBagImages(f.bag, f.topics.image);
#endif
  if (!source) source = OpenCamera(f);
  return check ? lslam::kExitOk : Import(*source, tracks, f.offset, f.out);
}

// The camera's flags of a subcommand: --video or --images (in one option group), --crop, --fps.
struct CameraOptions {
  CLI::Option_group* group = nullptr;
  CLI::Option* crop = nullptr;
};
CameraOptions AddCameraOptions(CLI::App* sub, const std::string& group, const std::string& what, ImportFlags& f) {
  CameraOptions c;
  c.group = sub->add_option_group(group, what);
  c.group->add_option("--video", f.video, "video file")->check(CLI::ExistingFile);
  c.group->add_option("--images", f.images, "folder of .png/.jpg frames in name order")->check(CLI::ExistingDirectory);
  c.crop = sub->add_option("--crop", f.crop, "x,y,w,h: use this rectangle of each video frame");
  sub->add_option("--fps", f.fps, "frame rate of --images, or of a video whose container gives none")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 10000.0));
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Import real recordings as flights (HDF5, format v1).", "lslam-import"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 1);
  app.require_subcommand(1);
  ImportFlags f;

  auto* px4 = lslam::app::AddSubcommand(app, flags, "px4",
                                        "a PX4 ULog (.ulg) plus the camera: a video, an image folder or a bag topic");
  px4->add_option("--ulog", f.ulog, "the flight controller's log")->required()->check(CLI::ExistingFile);
  const CameraOptions px4_camera = AddCameraOptions(px4, "frames", "the camera", f);
  auto* frames = px4_camera.group;
  px4->add_option("--offset", f.offset,
                  "seconds added to each frame's time to put it on the log's clock (0: the first frame at the "
                  "first vehicle_local_position sample)")
      ->capture_default_str();
  px4->add_option("--actions", f.actions,
                  "commands as actions: auto, actuator_controls, torque_thrust_setpoint, "
                  "attitude_setpoint, rates_setpoint, or none (docs/import.md)")
      ->capture_default_str();
  px4->add_flag("--list", f.list, "print the log's topics, message counts and length, write nothing");
  px4->add_option("--out", f.out, "flight file to write (atomically)");

  auto* euroc = lslam::app::AddSubcommand(app, flags, "euroc",
                                          "an EuRoC MAV sequence (ASL layout: mav0/cam0, state_groundtruth_estimate0)");
  euroc->add_option("--root", f.root, "the sequence folder (holding mav0/)")->required()->check(CLI::ExistingDirectory);
  euroc->add_option("--camera", f.camera, "the camera folder under mav0")->capture_default_str();
  euroc->add_option("--out", f.out, "flight file to write (atomically)")->required();
  auto* tum = lslam::app::AddSubcommand(app, flags, "tum", "a TUM RGB-D sequence (rgb.txt, groundtruth.txt)");
  tum->add_option("--root", f.root, "the sequence folder")->required()->check(CLI::ExistingDirectory);
  tum->add_option("--out", f.out, "flight file to write (atomically)")->required();

  auto* frames_cmd = lslam::app::AddSubcommand(
      app, flags, "frames", "a video or an image folder alone (no odometry, no commands): unlabelled training data");
  const CameraOptions frames_camera = AddCameraOptions(frames_cmd, "camera", "the frames", f);
  frames_cmd->add_option("--first", f.first, "the first frame to keep (0-based)")->capture_default_str();
  frames_cmd->add_option("--last", f.last, "the last frame to keep (inclusive; -1: to the end)")->capture_default_str();
  frames_cmd->add_option("--out", f.out, "flight file to write (atomically)")->required();

#ifdef LSLAM_HAVE_ROS
  auto* bag_cmd = lslam::app::AddSubcommand(app, flags, "bag",
                                            "a ROS 1 bag: sensor_msgs/Image or CompressedImage, nav_msgs/Odometry or "
                                            "geometry_msgs/PoseStamped (topics are listed when not given)");
  bag_cmd->add_option("--bag", f.bag, "the bag (format 2.0)")->required()->check(CLI::ExistingFile);
  bag_cmd->add_option("--image-topic", f.topics.image, "the camera");
  bag_cmd->add_option("--odom-topic", f.topics.odometry, "the odometry");
  bag_cmd->add_option("--groundtruth-topic", f.topics.groundtruth, "optional: ground truth poses");
  bag_cmd->add_option("--out", f.out, "flight file to write (atomically)")->required();
  frames->add_option("--bag", f.bag, "ROS 1 bag holding the camera (with --image-topic)")->check(CLI::ExistingFile);
  px4->add_option("--image-topic", f.topics.image, "the camera topic of --bag");
#endif

  return lslam::app::Main(app, argc, argv, flags, [&] {
    if (!flags.config.empty() || !flags.sets.empty()) {
      throw lslam::ConfigError("--config/--set: lslam-import has no config; its flags say everything");
    }
    f.crop_given = px4_camera.crop->count() + frames_camera.crop->count() > 0;
#ifdef LSLAM_HAVE_ROS
    if (*bag_cmd) return ImportBag(f, flags.check);
#endif
    if (*euroc || *tum) return ImportDataset(f, bool(*euroc), flags.check);
    if (*frames_cmd) return ImportFrames(f, flags.check);
    return ImportPx4(f, flags.check);
  });
}
