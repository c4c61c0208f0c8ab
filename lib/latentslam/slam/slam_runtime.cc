#include "latentslam/slam/slam_runtime.h"

#include <chrono>
#include <stdexcept>
#include <string>

#include "latentslam/util/errors.h"

namespace lslam {
namespace {
using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }
}  // namespace

SlamRuntime::SlamRuntime(const SlamConfig& config, std::unique_ptr<ViewCells> view_cells)
    : config_(config),
      view_cells_(std::move(view_cells)),
      odometry_(config.odometry),
      pose_cells_(config.pose_cells),
      map_(config.experience_map, PoseCellGrid{config.pose_cells.dim_xy, config.pose_cells.dim_th}) {}

void SlamRuntime::Restore(const MapSnapshot& m) {
  if (m.kind != config_.view_cells.kind) {
    throw DataError(m.source + ": view_cells.kind: the map has " + Name(m.kind) + " view cells, this run uses " +
                    Name(config_.view_cells.kind));
  }
  if (m.descriptor_size != view_cells_->descriptor_size()) {
    throw DataError(m.source + ": view_cells.descriptor_size: " + std::to_string(m.descriptor_size) +
                    ", but this run's view cells have " + std::to_string(view_cells_->descriptor_size()) +
                    " (another model or template size?)");
  }
  if (view_cells_->size() > 0) throw std::logic_error("SlamRuntime::Restore after the first frame");
  for (int id = 0; id < m.view_cells(); ++id) {
    view_cells_->Restore(m.descriptors.data() + size_t(id) * size_t(m.descriptor_size));
    pose_cells_.RestoreViewCell(m.view_cell_poses[size_t(id)]);
  }
  map_.Restore(m.experiences, m.links);
}

MapSnapshot SlamRuntime::Snapshot() const {
  MapSnapshot m;
  m.kind = config_.view_cells.kind;
  m.descriptor_size = view_cells_->descriptor_size();
  for (int id = 0; id < view_cells_->size(); ++id) {
    const float* d = view_cells_->descriptor(id);
    m.descriptors.insert(m.descriptors.end(), d, d + m.descriptor_size);
    m.view_cell_poses.push_back(pose_cells_.view_cell_position(id));
  }
  m.experiences = map_.experiences();
  m.links = map_.links();
  return m;
}

FrameResult SlamRuntime::Step(const FrameView& frame, const Pose2& estimate) { return Process(frame, estimate, {}); }

FrameResult SlamRuntime::StepWithMotion(const FrameView& frame, const Motion& motion) {
  return Process(frame, std::nullopt, motion);
}

FrameResult SlamRuntime::Process(const FrameView& frame, const std::optional<Pose2>& estimate, const Motion& motion) {
  FrameResult r;
  const auto t0 = Clock::now();
  if (estimate) {
    r.odometry = odometry_.Step(*estimate, frame.prev_action, frame.action_size);
  } else {
    r.odometry.motion = motion;
  }
  r.view = view_cells_->Observe(frame);
  const auto t1 = Clock::now();
  r.peak = pose_cells_.Step(r.view.cell, r.odometry.motion);
  const auto t2 = Clock::now();
  r.experience = map_.Step(r.odometry.motion, r.view.cell, r.peak);
  r.map_pose = map_.pose();
  r.offset = map_.since_current();
  const auto t3 = Clock::now();
  r.ms_view = Ms(t0, t1);
  r.ms_pose_cells = Ms(t1, t2);
  r.ms_experience = Ms(t2, t3);
  r.ms_total = Ms(t0, t3);
  return r;
}

}  // namespace lslam
