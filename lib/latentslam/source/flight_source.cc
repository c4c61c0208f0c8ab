#include "latentslam/source/flight_source.h"

#include "latentslam/io/flight.h"
#include "latentslam/source/frame_buffer.h"
#include "latentslam/source/frame_rate.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {

// ---------------------------------------------------------------------------------------------

class FlightSource final : public FrameSource {
 public:
  explicit FlightSource(const std::string& path)
      : reader_(path), rate_(MedianRate(reader_.tracks().timestamps, 10.0)) {}

  bool Next(Frame& f) override {
    if (next_ >= reader_.size()) return false;
    const FlightTracks& t = reader_.tracks();
    const size_t i = next_++;
    PrepareRgb(f.rgb, reader_.height(), reader_.width());
    reader_.ReadFrames(i, 1, f.rgb.data);
    f.index = static_cast<int64_t>(i);
    f.timestamp = t.timestamps[i];
    f.odometry = t.odometry.row(static_cast<Eigen::Index>(i)).transpose();
    const float* a = t.actions.data() + i * static_cast<size_t>(t.actions.cols());
    if (HasCommands(t)) {
      f.action.assign(a, a + t.actions.cols());
    } else {
      f.action.clear();  // recorded without commands: the model gets zeros, as from a video
    }
    if (t.has_groundtruth()) {
      const Eigen::Index g = t.groundtruth.cols();
      if (!f.groundtruth || f.groundtruth->size() != g) f.groundtruth.emplace(g);
      *f.groundtruth = t.groundtruth.row(static_cast<Eigen::Index>(i)).transpose();
    } else {
      f.groundtruth.reset();
    }
    return true;
  }
  double frame_rate_hz() const override { return rate_; }
  int64_t frame_count() const override { return static_cast<int64_t>(reader_.size()); }
  std::vector<std::string> action_names() const override {
    return HasCommands(reader_.tracks()) ? reader_.tracks().action_names : std::vector<std::string>{};
  }
  std::string label() const override { return "flight " + Summarize(reader_); }

 private:
  FlightReader reader_;
  double rate_;
  size_t next_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> OpenFlightSource(const std::string& h5) { return std::make_unique<FlightSource>(h5); }

}  // namespace lslam
