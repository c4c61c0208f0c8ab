#include "latentslam/slam/odometry_filter.h"

#include <cmath>

namespace lslam {

OdometryFilter::OdometryFilter(const OdometryOptions& options)
    : options_(options), bridge_actions_(options.bridge == OdometryBridge::kActions) {}

bool OdometryFilter::Plausible(const Motion& m, int frames) const {
  return options_.max_step_m <= 0 || std::hypot(m.forward_m, m.left_m) <= options_.max_step_m * frames;
}

OdometryStep OdometryFilter::Step(const Pose2& estimate, const Motion& predicted) {
  OdometryStep out;
  if (!started_) {
    started_ = true;
    anchor_ = last_ = estimate;
    return out;
  }
  ++since_anchor_;
  const Motion bridge = bridge_actions_ ? predicted : Motion{};
  const double r = options_.reset_radius_m;
  const bool at_origin = std::hypot(estimate.x, estimate.y) <= r;
  const bool leapt = std::hypot(estimate.x - last_.x, estimate.y - last_.y) > r;
  if (at_origin && leapt) {
    // A reset: bridge this frame and continue in the estimate's new frame.
    out.motion = bridge;
    out.bridged = out.reset = true;
    anchor_ = last_ = estimate;
    since_anchor_ = 0;
    bridged_ = {};
    return out;
  }
  const Motion from_anchor = Between(anchor_, estimate);
  if (Plausible(from_anchor, since_anchor_)) {
    // Good (or back after a jump): hand out what is left of the motion since the anchor.
    out.motion = Compose(Inverse(bridged_), from_anchor);
  } else if (since_anchor_ > 1 && Plausible(Between(last_, estimate), 1)) {
    // The estimate carries on from where it jumped: adopt it.
    out.motion = Between(last_, estimate);
  } else {
    out.motion = bridge;
    out.bridged = out.jump = true;
    bridged_ = Compose(bridged_, bridge);
    last_ = estimate;
    return out;
  }
  anchor_ = last_ = estimate;
  since_anchor_ = 0;
  bridged_ = {};
  return out;
}

}  // namespace lslam
