#include "latentslam/slam/closure_gate.h"

#include <algorithm>
#include <cmath>

namespace lslam {

void ClosureGate::Fly(const Motion& motion) {
  odometry_ = Apply(odometry_, motion);
  const double flown = std::hypot(motion.forward_m, motion.left_m);
  flown_m_ += flown;
  flown_since_closure_m_ += flown;
}

void ClosureGate::Accepted() {
  flown_since_closure_m_ = 0;
  candidates_.clear();
}

void ClosureGate::Reset() { Accepted(); }

bool ClosureGate::Plausible(int to, const Pose2& here, const std::vector<Experience>& experiences) {
  if (options_.closure_gate_m <= 0) return true;
  candidates_.push_back({to, odometry_, flown_m_});
  size_t drop = 0;
  while (candidates_.size() - drop > static_cast<size_t>(options_.closure_sequence) &&
         (candidates_.size() - drop > kMaxCandidates ||
          flown_m_ - candidates_[drop].flown_m > options_.closure_sequence_window_m)) {
    ++drop;
  }
  candidates_.erase(candidates_.begin(), candidates_.begin() + drop);
  const Pose2& there = experiences[to].pose;
  if (std::abs(WrapAngle(here.yaw - there.yaw)) > options_.closure_gate_yaw_deg * kPi / 180.0) return false;
  const double off = std::hypot(here.x - there.x, here.y - there.y);
  if (off <= options_.closure_gate_m) return true;
  return off <= options_.closure_gate_m + options_.closure_gate_per_m * flown_since_closure_m_ &&
         SequenceAgrees(experiences);
}

bool ClosureGate::SequenceAgrees(const std::vector<Experience>& experiences) const {
  if (static_cast<int>(candidates_.size()) < options_.closure_sequence) return false;
  const Candidate* chain = &candidates_.back();  // the chain's oldest member so far
  int length = 1;
  double turn_min = 0, turn_max = 0;  // headings relative to the newest candidate's
  for (auto c = candidates_.rbegin() + 1; c != candidates_.rend(); ++c) {
    if (c->experience == chain->experience) continue;
    const Motion mapped = Between(experiences[c->experience].pose, experiences[chain->experience].pose);
    const Motion flown = Between(c->odometry, chain->odometry);
    if (std::hypot(mapped.forward_m - flown.forward_m, mapped.left_m - flown.left_m) > options_.closure_sequence_m) {
      continue;
    }
    const double turn = WrapAngle(c->odometry.yaw - candidates_.back().odometry.yaw);
    turn_min = std::min(turn_min, turn);
    turn_max = std::max(turn_max, turn);
    ++length;
    chain = &*c;
  }
  return length >= options_.closure_sequence && turn_max - turn_min >= options_.closure_sequence_turn_deg * kPi / 180.0;
}

}  // namespace lslam
