#include "latentslam/slam/experience_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace lslam {

ExperienceMap::ExperienceMap(const ExperienceMapOptions& options, const PoseCellGrid& grid)
    : options_(options), dim_xy_(grid.dim_xy), dim_th_(grid.dim_th) {}

Pose2 ExperienceMap::pose() const {
  if (current_ < 0) return since_current_;
  return Apply(experiences_[current_].pose,
               {since_current_.x, since_current_.y, since_current_.yaw});
}

ExperienceStep ExperienceMap::Step(const Motion& motion, int view_cell,
                                   const PoseCellPosition& peak) {
  since_current_ = Apply(since_current_, motion);
  odometry_ = Apply(odometry_, motion);
  const double flown = std::hypot(motion.forward_m, motion.left_m);
  flown_m_ += flown;
  flown_since_closure_m_ += flown;
  ExperienceStep step;
  if (view_cell < 0) {
    // No view, no decision: keep accumulating odometry.
    last_view_ = -1;
    step.experience = current_;
    return step;
  }
  if (view_cell >= static_cast<int>(first_of_view_.size())) {
    first_of_view_.resize(view_cell + 1, -1);
  }
  if (current_ < 0 || first_of_view_[view_cell] < 0) {
    Create(view_cell, peak);
    step.created = true;
  } else {
    const double moved =
        PoseCellDistance(peak, experiences_[current_].pose_cells, dim_xy_, dim_th_);
    if (moved > options_.delta_pc_threshold || view_cell != last_view_) {
      // The nearest other experience of this view cell in pose-cell space, among those linked to
      // the current one or made far enough back to close a loop.
      int best = -1;
      double best_distance = std::numeric_limits<double>::infinity();
      for (int e = first_of_view_[view_cell]; e >= 0; e = experiences_[e].next_of_view) {
        if (e == current_) continue;
        if (flown_m_ - made_at_m_[e] < options_.closure_min_loop_m && !Linked(current_, e)) continue;
        const double d = PoseCellDistance(peak, experiences_[e].pose_cells, dim_xy_, dim_th_);
        if (d < best_distance) {
          best_distance = d;
          best = e;
        }
      }
      const bool found = best >= 0 && best_distance < options_.delta_pc_threshold;
      step.refused_closure = found && !Linked(current_, best) && !Plausible(best);
      if (found && !step.refused_closure) {
        const Pose2 here = pose();
        step.loop_closure = Link(best);
        has_loop_ = has_loop_ || step.loop_closure;
        if (step.loop_closure) {
          links_.back().loop_closure = true;
          flown_since_closure_m_ = 0;
          candidates_.clear();
        }
        current_ = best;
        // A closure puts the platform at the experience (the correction the new link then
        // spreads through the graph). Moving on to an experience it is already linked to adds
        // no constraint, so the platform keeps its pose: only its reference experience changes.
        const Motion rel = Between(experiences_[best].pose, here);
        since_current_ = step.loop_closure ? Pose2{} : Pose2{rel.forward_m, rel.left_m, rel.yaw_rad};
      } else {
        Create(view_cell, peak);
        step.created = true;
      }
    }
  }
  last_view_ = view_cell;
  if (options_.least_squares_iterations > 0) {
    if (step.loop_closure) SolveLeastSquares(options_.least_squares_iterations);
  } else if (step.loop_closure || (options_.relax_every_frame && has_loop_)) {
    Relax(options_.relaxation_loops);
  }
  step.experience = current_;
  return step;
}

int ExperienceMap::Create(int view_cell, const PoseCellPosition& peak) {
  Experience e;
  e.pose_cells = peak;
  e.view_cell = view_cell;
  e.pose = current_ >= 0 ? pose() : Pose2{};
  e.next_of_view = first_of_view_[view_cell];
  const int id = static_cast<int>(experiences_.size());
  experiences_.push_back(e);
  made_at_m_.push_back(flown_m_);
  first_of_view_[view_cell] = id;
  if (current_ >= 0) Link(id);
  current_ = id;
  since_current_ = {};
  return id;
}

bool ExperienceMap::Linked(int a, int b) const {
  for (int l = experiences_[a].first_link_out; l >= 0; l = links_[l].next_out) {
    if (links_[l].to == b) return true;
  }
  for (int l = experiences_[a].first_link_in; l >= 0; l = links_[l].next_in) {
    if (links_[l].from == b) return true;
  }
  return false;
}

bool ExperienceMap::Plausible(int to) {
  if (options_.closure_gate_m <= 0 || to < restored_) return true;
  candidates_.push_back({to, odometry_, flown_m_});
  size_t drop = 0;
  while (candidates_.size() - drop > static_cast<size_t>(options_.closure_sequence) &&
         (candidates_.size() - drop > kMaxCandidates ||
          flown_m_ - candidates_[drop].flown_m > options_.closure_sequence_window_m)) {
    ++drop;
  }
  candidates_.erase(candidates_.begin(), candidates_.begin() + drop);
  const Pose2 here = pose();
  const Pose2& there = experiences_[to].pose;
  if (std::abs(WrapAngle(here.yaw - there.yaw)) > options_.closure_gate_yaw_deg * kPi / 180.0) return false;
  const double off = std::hypot(here.x - there.x, here.y - there.y);
  if (off <= options_.closure_gate_m) return true;
  return off <= options_.closure_gate_m + options_.closure_gate_per_m * flown_since_closure_m_ && SequenceAgrees();
}

bool ExperienceMap::SequenceAgrees() const {
  if (static_cast<int>(candidates_.size()) < options_.closure_sequence) return false;
  const Candidate* chain = &candidates_.back();  // the chain's oldest member so far
  int length = 1;
  double turn_min = 0, turn_max = 0;  // headings relative to the newest candidate's
  for (auto c = candidates_.rbegin() + 1; c != candidates_.rend(); ++c) {
    if (c->experience == chain->experience) continue;
    const Motion mapped = Between(experiences_[c->experience].pose, experiences_[chain->experience].pose);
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
  return length >= options_.closure_sequence &&
         turn_max - turn_min >= options_.closure_sequence_turn_deg * kPi / 180.0;
}

bool ExperienceMap::Link(int to) {
  if (to == current_ || Linked(current_, to)) return false;
  ExperienceLink link;
  link.from = current_;
  link.to = to;
  link.distance_m = std::hypot(since_current_.x, since_current_.y);
  link.heading_rad = link.distance_m > 0 ? std::atan2(since_current_.y, since_current_.x) : 0.0;
  link.facing_rad = since_current_.yaw;
  const int id = static_cast<int>(links_.size());
  link.next_out = experiences_[current_].first_link_out;
  link.next_in = experiences_[to].first_link_in;
  experiences_[current_].first_link_out = id;
  experiences_[to].first_link_in = id;
  links_.push_back(link);
  return true;
}

void ExperienceMap::Restore(const std::vector<Experience>& experiences,
                            const std::vector<ExperienceLink>& links) {
  experiences_.clear();
  made_at_m_.clear();
  candidates_.clear();
  links_.clear();
  first_of_view_.clear();
  for (const Experience& saved : experiences) {
    if (saved.view_cell < 0) throw std::invalid_argument("experience without a view cell");
    Experience e;
    e.pose_cells = saved.pose_cells;
    e.view_cell = saved.view_cell;
    e.pose = saved.pose;
    if (e.view_cell >= static_cast<int>(first_of_view_.size())) first_of_view_.resize(e.view_cell + 1, -1);
    e.next_of_view = first_of_view_[e.view_cell];
    first_of_view_[e.view_cell] = static_cast<int>(experiences_.size());
    experiences_.push_back(e);
    made_at_m_.push_back(-std::numeric_limits<double>::infinity());
  }
  const int n = static_cast<int>(experiences_.size());
  for (const ExperienceLink& saved : links) {
    if (saved.from < 0 || saved.from >= n || saved.to < 0 || saved.to >= n) {
      throw std::invalid_argument("link " + std::to_string(saved.from) + " -> " + std::to_string(saved.to) +
                                  " refers to no experience");
    }
    ExperienceLink l = saved;
    const int id = static_cast<int>(links_.size());
    l.next_out = experiences_[l.from].first_link_out;
    l.next_in = experiences_[l.to].first_link_in;
    experiences_[l.from].first_link_out = id;
    experiences_[l.to].first_link_in = id;
    links_.push_back(l);
  }
  current_ = -1;
  last_view_ = -1;
  since_current_ = {};
  has_loop_ = false;
  flown_since_closure_m_ = 0;
  restored_ = static_cast<int>(experiences_.size());
}

void ExperienceMap::Relax(int loops) {
  const double c = options_.correction;
  for (int i = 0; i < loops; ++i) {
    for (const ExperienceLink& link : links_) {
      Pose2& a = experiences_[link.from].pose;
      Pose2& b = experiences_[link.to].pose;
      // Where `a` and the link put `b`; both ends move to meet halfway (for correction 0.5).
      const double ex = b.x - (a.x + link.distance_m * std::cos(a.yaw + link.heading_rad));
      const double ey = b.y - (a.y + link.distance_m * std::sin(a.yaw + link.heading_rad));
      a.x += ex * c;
      a.y += ey * c;
      b.x -= ex * c;
      b.y -= ey * c;
      const double eyaw = WrapAngle(b.yaw - (a.yaw + link.facing_rad));
      a.yaw = WrapAngle(a.yaw + eyaw * c);
      b.yaw = WrapAngle(b.yaw - eyaw * c);
    }
  }
}

void ExperienceMap::SolveLeastSquares(int iterations) {
  poses_.clear();
  graph_.clear();
  for (const Experience& e : experiences_) poses_.push_back(e.pose);
  for (const ExperienceLink& l : links_) graph_.push_back({l.from, l.to, LinkStep(l), LinkWeight(l)});
  OptimisePoseGraph(poses_, graph_, iterations);
  for (size_t i = 0; i < experiences_.size(); ++i) experiences_[i].pose = poses_[i];
}

double ExperienceMap::LinkWeight(const ExperienceLink& link) const {
  if (options_.least_squares_closure_m <= 0) return 1.0;
  if (link.loop_closure) return 1.0 / options_.least_squares_closure_m;
  return 1.0 / std::max(link.distance_m, ExperienceMapOptions::kShortestLink);
}

}  // namespace lslam
