#include "latentslam/util/progress.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

namespace lslam {
double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string FormatDuration(double seconds) {
  const int t = int(std::max(0.0, seconds));
  return t >= 3600 ? fmt::format("{}h{:02}m", t / 3600, t / 60 % 60) : fmt::format("{}m{:02}s", t / 60, t % 60);
}

std::string ProgressBar(double fraction, int width) {
  const int filled = int(std::clamp(fraction, 0.0, 1.0) * width);
  return std::string(size_t(filled), '#') + std::string(size_t(width - filled), '.');
}

ProgressLine::ProgressLine(std::string what, int64_t total, ProgressOptions options)
    : what_(std::move(what)),
      total_(std::max<int64_t>(0, total)),
      options_(options),
      terminal_(options.terminal >= 0 ? options.terminal == 1 : isatty(fileno(options.out)) != 0),
      enabled_(spdlog::should_log(spdlog::level::info)) {}

ProgressLine::~ProgressLine() { Finish(); }

std::string ProgressLine::Text(int64_t done, double elapsed_s) const {
  const double rate = elapsed_s > 0 ? double(done) / elapsed_s : 0.0;
  if (total_ == 0) return fmt::format("{} {} | {:.0f} {}/s", what_, done, rate, what_);
  const double eta = rate > 0 ? double(total_ - done) / rate : 0.0;
  return fmt::format("{} {}/{} [{}] {:3.0f} % | {:.0f} {}/s | ETA {}", what_, done, total_,
                     ProgressBar(double(done) / double(total_), 30), 100.0 * double(done) / double(total_), rate, what_,
                     FormatDuration(eta));
}

void ProgressLine::Update(int64_t done) {
  if (enabled_) Update(done, SteadySeconds());
}

void ProgressLine::Update(int64_t done, double now_s) {
  if (!enabled_ || finished_) return;
  done_ = done;
  if (start_s_ < 0) {
    start_s_ = last_print_s_ = now_s;
    return;
  }
  const double interval = terminal_ ? 0.2 : options_.interval_s;
  if (now_s - last_print_s_ >= interval) Print(done, now_s);
}

void ProgressLine::Print(int64_t done, double now_s) {
  const std::string line = Text(done, now_s - start_s_);
  std::fprintf(options_.out, terminal_ ? "\r%s" : "%s\n", line.c_str());
  std::fflush(options_.out);
  last_print_s_ = now_s;
  shown_ = true;
}

void ProgressLine::Finish() {
  if (finished_) return;
  finished_ = true;
  if (!enabled_ || !shown_) return;
  if (terminal_) {
    std::fprintf(options_.out, "\r%s\n", Text(done_, SteadySeconds() - start_s_).c_str());
  }
  std::fflush(options_.out);
}

}  // namespace lslam
