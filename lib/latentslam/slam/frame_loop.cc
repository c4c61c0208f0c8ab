#include "latentslam/slam/frame_loop.h"

#include <chrono>
#include <thread>

namespace lslam {

FrameLoop::FrameLoop(SlamRuntime& runtime, const VisualOdometryOptions& visual_odometry)
    : runtime_(runtime), visual_odometry_(visual_odometry) {}

void FrameLoop::Skip(const Frame& frame) { prev_action_ = frame.action; }

FrameResult FrameLoop::Process(const Frame& frame) {
  const FrameView view{frame.rgb.data, frame.rgb.cols, frame.rgb.rows,
                       prev_action_.empty() ? nullptr : prev_action_.data(), int(prev_action_.size())};
  const double dt = first_ ? 0.0 : frame.timestamp - last_timestamp_;
  first_ = false;
  last_timestamp_ = frame.timestamp;
  FrameResult r;
  if (frame.odometry) {
    const Eigen::Vector4f& o = *frame.odometry;
    r = runtime_.Step(view, Pose2{o[0], o[1], o[3]});
  } else if (frame.velocity) {
    const Eigen::Vector3f& v = *frame.velocity;
    r = runtime_.StepWithMotion(view, {v[0] * dt, v[1] * dt, v[2] * dt});
  } else {
    r = runtime_.StepWithMotion(view, visual_odometry_.Step(frame.rgb));
  }
  prev_action_ = frame.action;
  return r;
}

namespace {

// `source` with its commands, or its motion (odometry and velocities), taken out of each frame.
class MaskedSource : public FrameSource {
 public:
  MaskedSource(std::unique_ptr<FrameSource> source, bool commands, bool motion)
      : source_(std::move(source)), commands_(commands), motion_(motion) {}
  bool Next(Frame& frame) override {
    const bool more = source_->Next(frame);
    if (commands_) frame.action.clear();
    if (motion_) {
      frame.odometry.reset();
      frame.velocity.reset();
    }
    return more;
  }
  double frame_rate_hz() const override { return source_->frame_rate_hz(); }
  int64_t frame_count() const override { return source_->frame_count(); }
  std::vector<std::string> action_names() const override {
    return commands_ ? std::vector<std::string>() : source_->action_names();
  }
  std::string label() const override {
    return source_->label() + (commands_ ? ", its commands not used" : "") +
           (motion_ ? ", its odometry not used (visual odometry)" : "");
  }

 private:
  std::unique_ptr<FrameSource> source_;
  bool commands_, motion_;
};

}  // namespace

std::unique_ptr<FrameSource> WithoutCommands(std::unique_ptr<FrameSource> source) {
  return std::make_unique<MaskedSource>(std::move(source), true, false);
}

std::unique_ptr<FrameSource> WithoutMotion(std::unique_ptr<FrameSource> source) {
  return std::make_unique<MaskedSource>(std::move(source), false, true);
}

FrameLoopStats RunFrameLoop(FrameSource& source, FrameLoop& loop, const FrameLoopOptions& options,
                            const std::function<void(const Frame&, const FrameResult&)>& on_frame) {
  using Clock = std::chrono::steady_clock;
  FrameLoopStats stats;
  const auto budget = std::chrono::duration<double>(1.0 / source.frame_rate_hz());
  stats.budget_ms = 1000.0 * budget.count();
  Frame frame;
  for (int64_t n = 0; n < options.first_frame && source.Next(frame); ++n) loop.Skip(frame);
  auto deadline = Clock::now();
  while (options.max_frames == 0 || stats.frames < options.max_frames) {
    if (options.stop != nullptr && options.stop->load()) {
      stats.stopped = true;
      break;
    }
    if (!source.Next(frame)) break;
    on_frame(frame, loop.Process(frame));
    ++stats.frames;
    if (options.realtime) {
      deadline += std::chrono::duration_cast<Clock::duration>(budget);
      if (Clock::now() > deadline) {
        ++stats.overruns;
        deadline = Clock::now();
      } else {
        std::this_thread::sleep_until(deadline);
      }
    }
  }
  return stats;
}

}  // namespace lslam
