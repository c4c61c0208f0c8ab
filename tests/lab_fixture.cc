#include "lab_fixture.h"

#include <map>

#include "flight_fixtures.h"
#include "latentslam/synth/flight_generator.h"
#include "latentslam/util/config.h"

namespace lslam::testing {

std::filesystem::path TinyLabFlight(int frames) {
  static std::map<int, std::filesystem::path> made;
  if (made.count(frames) > 0) return made[frames];
  const auto path = TestDir("tiny-lab-" + std::to_string(frames)) / "tiny.h5";
  const auto doc = config::LoadDocument(synth::PresetPath("tiny").string(),
                                        {"frames=" + std::to_string(frames), "odometry.resets_per_minute=8"});
  const auto c = config::Parse<synth::SynthConfig>(doc);
  const synth::Scene scene = synth::BuildScene(c.scene, c.scene_seed);
  synth::GenerateFlight(c, scene, path);
  made[frames] = path;
  return path;
}

}  // namespace lslam::testing
