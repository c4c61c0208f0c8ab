#include "latentslam/synth/flight_generator.h"

#include <chrono>
#include <random>

#include "latentslam/io/flight.h"
#include "latentslam/synth/camera_effects.h"
#include "latentslam/synth/flight_model.h"
#include "latentslam/synth/odometry_model.h"
#include "latentslam/synth/preview.h"
#include "latentslam/synth/renderer.h"

namespace lslam::synth {

FlightStats GenerateFlight(const SynthConfig& c, const Scene& scene, const std::filesystem::path& out,
                           const std::filesystem::path& preview_dir,
                           const std::function<void(int frames_done)>& on_frame) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  FlightStats stats;
  // Domain randomisation: the flight's camera drawn from its seed, the field of view included.
  const CameraEffects effects = DrawCameraEffects(c.camera_effects, c.seed);
  CameraOptions camera = c.camera;
  if (c.camera_effects.enabled) camera.hfov_deg = effects.hfov_deg;
  const Renderer renderer(scene, camera);
  std::mt19937_64 drift_rng(c.seed * 7919ull + 1);
  std::normal_distribution<double> drift_step(0, c.camera_effects.exposure_drift);
  double log_gain_drift = 0;
  FlightModel drone(c.route, c.seed);
  OdometryModel odometry(c.odometry, drone.state(), c.seed);

  FlightWriter::Options wo;
  wo.width = c.camera.width;
  wo.height = c.camera.height;
  wo.groundtruth_columns = DefaultGroundTruthColumns();
  wo.compression_level = c.compression_level;
  FlightWriter writer(out, wo);

  const double dt = 1.0 / c.frame_rate_hz;
  const bool preview = !preview_dir.empty();
  constexpr int kSamples = 16;
  std::vector<SampledFrame> samples;
  std::vector<Eigen::Vector2f> gt_track, odo_track;
  std::vector<uint8_t> rgb(size_t(c.camera.width) * size_t(c.camera.height) * 3);
  Eigen::Vector4f odo(0, 0, drone.state().position.z(), drone.state().yaw);
  double render_s = 0;

  for (int n = 0; n < c.frames; ++n) {
    // Frame n shows the state after n frame periods; its action is the command sent then.
    const DroneState s = drone.state();
    const DroneCommand cmd = drone.Step(dt);
    const CameraPose pose{s.position, s.yaw, s.pitch, s.roll};
    const auto r0 = Clock::now();
    renderer.Render(pose, c.seed * 1000003ull + uint64_t(n), rgb.data());
    if (c.camera_effects.enabled) {
      // Auto exposure: a random walk pulled back towards the flight's gain.
      log_gain_drift = 0.95 * log_gain_drift + drift_step(drift_rng);
      cv::Mat frame(c.camera.height, c.camera.width, CV_8UC3, rgb.data());
      ApplyCameraEffects(effects, log_gain_drift, c.seed * 1000003ull + uint64_t(n), frame);
    }
    render_s += std::chrono::duration<double>(Clock::now() - r0).count();

    const float action[4] = {cmd.yaw, cmd.pitch, cmd.roll, cmd.thrust};
    const float odom[4] = {odo.x(), odo.y(), odo.z(), odo.w()};
    const float gt[6] = {s.position.x(), s.position.y(), s.position.z(), s.yaw, s.roll, s.pitch};
    writer.Append(rgb.data(), double(n) * dt, action, odom, gt);

    if (preview) {
      gt_track.emplace_back(s.position.head<2>());
      odo_track.emplace_back(odo.head<2>());
      if (n % std::max(1, c.frames / kSamples) == 0 && int(samples.size()) < kSamples) {
        samples.push_back({n, rgb});
      }
    }
    stats.distance_m += (drone.state().position - s.position).norm();
    odo = odometry.Update(drone.state(), dt);
    if (on_frame) on_frame(n + 1);
  }
  writer.Finish();
  if (preview) {
    std::filesystem::create_directories(preview_dir);
    WriteContactSheet(preview_dir / "contact_sheet.png", samples, c.camera.width, c.camera.height);
    WritePlan(preview_dir / "route.png", scene, gt_track, odo_track);
  }
  stats.frames = c.frames;
  stats.resets = odometry.resets();
  stats.waypoints_reached = drone.waypoints_reached();
  stats.render_seconds = render_s;
  stats.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return stats;
}

}  // namespace lslam::synth
