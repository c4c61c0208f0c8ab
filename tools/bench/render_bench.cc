// Render speed of lslam-synth's ray caster at the default 160x120, one thread: frames/s is
// items_per_second. Poses come from flying the lab-test route, so the mix of views (aisles,
// turns at the ends, walls) is the real one.
#include <benchmark/benchmark.h>

#include "latentslam/synth/flight_model.h"
#include "latentslam/synth/renderer.h"
#include "latentslam/synth/synth_config.h"

namespace lslam::synth {
namespace {

std::vector<CameraPose> LabTestPoses(const SynthConfig& c) {
  FlightModel drone(c.route, c.seed);
  std::vector<CameraPose> poses;
  for (int n = 0; n < c.frames; ++n) {
    const DroneState& s = drone.state();
    poses.push_back({s.position, s.yaw, s.pitch, s.roll});
    drone.Step(1.0 / c.frame_rate_hz);
  }
  return poses;
}

void BM_RenderLabTest(benchmark::State& state) {
  SynthConfig c = config::Load<SynthConfig>(PresetPath("lab-test").string());
  c.camera.width = int(state.range(0));
  c.camera.height = int(state.range(0)) * 3 / 4;
  const Scene scene = BuildScene(c.scene, c.scene_seed);
  const Renderer renderer(scene, c.camera);
  const auto poses = LabTestPoses(c);
  std::vector<uint8_t> rgb(size_t(c.camera.width) * size_t(c.camera.height) * 3);
  size_t i = 0;
  for (auto _ : state) {
    renderer.Render(poses[i % poses.size()], i, rgb.data());
    benchmark::DoNotOptimize(rgb.data());
    ++i;
  }
  state.SetItemsProcessed(int64_t(state.iterations()));
  state.SetLabel(std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height) + ", " +
                 std::to_string(scene.boxes.size()) + " boxes");
}
BENCHMARK(BM_RenderLabTest)->Arg(64)->Arg(160)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace
}  // namespace lslam::synth

BENCHMARK_MAIN();
