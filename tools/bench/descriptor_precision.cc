// How far the bf16 native posterior step's descriptors drift from the fp32 step's over whole
// flights: both filters run free (each on its own recurrence, as lslam-run runs one), fed the same
// frames and commands, and the cosine distance between their means is taken frame by frame.
//   descriptor_precision FLIGHT.h5...
// Prints, per flight and over all, the worst, 99th-percentile and median cosine distance, and the
// largest relative difference of the posterior std (what the uncertainty limit reads).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "latentslam/infer/posterior_filter.h"
#include "latentslam/infer/torch_threads.h"
#include "latentslam/io/flight.h"

namespace {

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * double(v.size() - 1) + 0.5))];
}

void Print(const char* name, const std::vector<double>& cosine, double std_rel) {
  std::printf("| %s | %zu | %.3g | %.3g | %.3g | %.3g |\n", name, cosine.size(), Percentile(cosine, 1.0),
              Percentile(cosine, 0.99), Percentile(cosine, 0.5), std_rel);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace lslam;
  infer::SetTorchThreads(1);
  infer::PosteriorFilter fp32(infer::DefaultModelPath(), infer::PosteriorBackend::kNative);
  infer::PosteriorFilter bf16(infer::DefaultModelPath(), infer::PosteriorBackend::kNativeBf16);
  if (bf16.info().backend != "native_bf16") {
    std::fprintf(stderr, "no bf16 native step on this CPU (%s runs)\n", bf16.info().backend.c_str());
    return 1;
  }
  std::printf("| flight | frames | worst cosine distance | p99 | median | largest relative std difference |\n");
  std::printf("|---|---|---|---|---|---|\n");
  std::vector<double> all;
  double all_std = 0;
  for (int i = 1; i < argc; ++i) {
    const FlightReader flight(argv[i]);
    const auto& actions = flight.tracks().actions;
    std::vector<uint8_t> rgb(flight.frame_bytes());
    std::vector<double> cosine;
    double std_rel = 0;
    fp32.Reset(), bf16.Reset();
    for (size_t n = 0; n < flight.size(); ++n) {
      flight.ReadFrames(n, 1, rgb.data());
      const float* prev = n > 0 ? actions.row(long(n - 1)).data() : nullptr;
      const FrameView view{rgb.data(), flight.width(), flight.height(), prev, n > 0 ? int(actions.cols()) : 0};
      const int d = fp32.size();
      const float* m = fp32.Encode(view);
      const std::vector<float> mean(m, m + d), stddev(fp32.uncertainty(), fp32.uncertainty() + d);
      const float* b = bf16.Encode(view);
      double dot = 0, na = 0, nb = 0;
      for (int k = 0; k < d; ++k) {
        dot += double(mean[size_t(k)]) * b[k], na += double(mean[size_t(k)]) * mean[size_t(k)],
            nb += double(b[k]) * b[k];
        const double s = stddev[size_t(k)];
        std_rel = std::max(std_rel, std::abs(double(bf16.uncertainty()[k]) - s) / s);
      }
      cosine.push_back(1.0 - dot / std::sqrt(na * nb));
    }
    Print(argv[i], cosine, std_rel);
    all.insert(all.end(), cosine.begin(), cosine.end());
    all_std = std::max(all_std, std_rel);
  }
  if (argc > 2) Print("all", all, all_std);
  return 0;
}
