#include "latentslam/slam/experience_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "latentslam/slam/graph_window.h"
#include "latentslam/slam/robust_pose_graph.h"

namespace lslam {

ExperienceMap::ExperienceMap(const ExperienceMapOptions& options, const PoseCellGrid& grid)
    : options_(options), dim_xy_(grid.dim_xy), dim_th_(grid.dim_th), gate_(options.gate) {}

Pose2 ExperienceMap::pose() const {
  if (current_ < 0) return since_current_;
  return Apply(experiences_[current_].pose, {since_current_.x, since_current_.y, since_current_.yaw});
}

ExperienceStep ExperienceMap::Step(const Motion& motion, int view_cell, const PoseCellPosition& peak) {
  since_current_ = Apply(since_current_, motion);
  gate_.Fly(motion);
  flown_m_ += std::hypot(motion.forward_m, motion.left_m);
  ExperienceStep step;
  if (view_cell < 0) {
    // No view, no decision but one: a node of its own once the platform has left the current
    // experience (new_experience_m / _deg), which no view will recall.
    if (current_ >= 0 && LeftCurrent()) {
      Create(-1, peak);
      step.created = true;
    }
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
    const double moved = PoseCellDistance(peak, experiences_[current_].pose_cells, dim_xy_, dim_th_);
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
      step.refused_closure =
          found && !Linked(current_, best) && best >= restored_ && !gate_.Plausible(best, pose(), experiences_);
      if (found && !step.refused_closure) {
        const Pose2 here = pose();
        step.loop_closure = Link(best);
        has_loop_ = has_loop_ || step.loop_closure;
        if (step.loop_closure) {
          links_.back().loop_closure = true;
          gate_.Accepted();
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
    if (!step.created && !step.loop_closure && LeftCurrent()) {
      Create(view_cell, peak);
      step.created = true;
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
  const int id = static_cast<int>(experiences_.size());
  if (view_cell >= 0) {
    e.next_of_view = first_of_view_[view_cell];
    first_of_view_[view_cell] = id;
  }
  experiences_.push_back(e);
  made_at_m_.push_back(flown_m_);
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

bool ExperienceMap::LeftCurrent() const {
  return (options_.new_experience_m > 0 &&
          std::hypot(since_current_.x, since_current_.y) > options_.new_experience_m) ||
         (options_.new_experience_deg > 0 && std::abs(since_current_.yaw) > options_.new_experience_deg * kPi / 180.0);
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

void ExperienceMap::Restore(const std::vector<Experience>& experiences, const std::vector<ExperienceLink>& links) {
  experiences_.clear();
  made_at_m_.clear();
  gate_.Reset();
  links_.clear();
  first_of_view_.clear();
  for (const Experience& saved : experiences) {
    if (saved.view_cell < -1)
      throw std::invalid_argument("experience with view cell " + std::to_string(saved.view_cell));
    Experience e;
    e.pose_cells = saved.pose_cells;
    e.view_cell = saved.view_cell;
    e.pose = saved.pose;
    if (e.view_cell >= 0) {  // -1: a node made without a view, which no view recalls
      if (e.view_cell >= static_cast<int>(first_of_view_.size())) first_of_view_.resize(e.view_cell + 1, -1);
      e.next_of_view = first_of_view_[e.view_cell];
      first_of_view_[e.view_cell] = static_cast<int>(experiences_.size());
    }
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
  const int n = int(experiences_.size());
  inner_.clear();
  for (int window = options_.least_squares_window;; window *= 2) {
    // A window of more than half the map costs about what the whole graph does.
    const bool grown = !inner_.empty() && 2 * window > n;
    if (window <= 0 || window >= n - 1 || grown || links_.empty()) {
      SolveWhole(iterations);
      return;
    }
    // The first window's solve is checked against one twice as large; the larger one is kept once
    // it moves the smaller one's experiences no more than least_squares_window_settle_m.
    const bool checked = !inner_.empty();
    const double moved = SolveWindow(window, iterations);
    if (options_.least_squares_window_settle_m <= 0 || (checked && moved <= options_.least_squares_window_settle_m)) {
      return;
    }
  }
}

void ExperienceMap::SolveWhole(int iterations) {
  poses_.clear();
  graph_.clear();
  for (const Experience& e : experiences_) poses_.push_back(e.pose);
  for (const ExperienceLink& l : links_) AddToSolve(l, l.from, l.to);
  Fit(iterations, 1);
  for (size_t i = 1; i < poses_.size(); ++i) experiences_[i].pose = poses_[i];
}

double ExperienceMap::SolveWindow(int window, int iterations) {
  std::vector<int> free = NearestExperiences(experiences_, links_, int(links_.size()) - 1, window);
  // The solve's poses: experience e is local_[e] (-1: not in it), those held still first.
  local_.resize(experiences_.size(), -1);
  for (const int e : free) local_[size_t(e)] = 0;  // marks free
  // The window's boundary: experiences outside it linked to one inside, held still.
  solve_ids_.clear();
  for (const int e : free) {
    const Experience& x = experiences_[size_t(e)];
    for (int l = x.first_link_out; l >= 0; l = links_[size_t(l)].next_out) AddBoundary(links_[size_t(l)].to);
    for (int l = x.first_link_in; l >= 0; l = links_[size_t(l)].next_in) AddBoundary(links_[size_t(l)].from);
  }
  const int fixed = std::max(1, int(solve_ids_.size()));
  solve_ids_.insert(solve_ids_.end(), free.begin(), free.end());
  for (size_t i = 0; i < solve_ids_.size(); ++i) local_[size_t(solve_ids_[i])] = int(i);
  poses_.clear();
  graph_.clear();
  for (const int e : solve_ids_) poses_.push_back(experiences_[size_t(e)].pose);
  // Each link with a free end once: out of a free experience, or into one from the boundary.
  for (const int e : free) {
    const Experience& x = experiences_[size_t(e)];
    for (int l = x.first_link_out; l >= 0; l = links_[size_t(l)].next_out) {
      AddToSolve(links_[size_t(l)], local_[size_t(e)], local_[size_t(links_[size_t(l)].to)]);
    }
    for (int l = x.first_link_in; l >= 0; l = links_[size_t(l)].next_in) {
      const int from = local_[size_t(links_[size_t(l)].from)];
      if (from < fixed) AddToSolve(links_[size_t(l)], from, local_[size_t(e)]);
    }
  }
  Fit(iterations, fixed);
  // The most an experience of inner_ moved (m, or rad of heading). inner_ is among `free`: the
  // breadth-first order does not depend on the budget, so a larger window holds a smaller one.
  double moved = 0;
  for (const int e : inner_) {
    const Pose2& was = experiences_[size_t(e)].pose;
    const Pose2& now = poses_[size_t(local_[size_t(e)])];
    moved = std::max({moved, std::abs(now.x - was.x), std::abs(now.y - was.y), std::abs(WrapAngle(now.yaw - was.yaw))});
  }
  for (size_t i = size_t(fixed); i < solve_ids_.size(); ++i) experiences_[size_t(solve_ids_[i])].pose = poses_[i];
  for (const int e : solve_ids_) local_[size_t(e)] = -1;
  inner_ = std::move(free);
  return moved;
}

void ExperienceMap::AddToSolve(const ExperienceLink& link, int from, int to) {
  graph_.push_back(
      {from, to, LinkStep(link), LinkWeight(link), link.loop_closure ? options_.least_squares_closure_loss_m : 0});
}

void ExperienceMap::Fit(int iterations, int fixed) {
  if (options_.least_squares_solver == GraphSolver::kCeres) {
    OptimisePoseGraphRobust(poses_, graph_, iterations, fixed);
  } else {
    solver_.Optimise(poses_, graph_, iterations, fixed);
  }
}

void ExperienceMap::AddBoundary(int e) {
  if (local_[size_t(e)] != -1) return;
  local_[size_t(e)] = 1;  // marks boundary
  solve_ids_.push_back(e);
}

double ExperienceMap::LinkWeight(const ExperienceLink& link) const {
  if (options_.least_squares_closure_m <= 0) return 1.0;
  if (link.loop_closure) return 1.0 / options_.least_squares_closure_m;
  return 1.0 / std::max(link.distance_m, ExperienceMapOptions::kShortestLink);
}

}  // namespace lslam
