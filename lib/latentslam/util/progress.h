// A progress line on stderr for long work (lslam-synth, lslam-run, lslam-eval): items done, of
// how many when known, the rate and the time left. On a terminal it is a live bar redrawn in place
// (at most five times a second); otherwise, as in CI logs, one line every few seconds. It prints
// only while spdlog logs at info level or below, so --log-level warn silences it.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace lslam {

// Seconds on a steady clock (for intervals only).
double SteadySeconds();
// "4m05s", or "1h02m" from an hour on.
std::string FormatDuration(double seconds);
// A bar of `width` characters, '#' for the done `fraction` (clamped to 0..1), '.' for the rest.
std::string ProgressBar(double fraction, int width);

struct ProgressOptions {
  double interval_s = 5.0;  // between lines when the output is not a terminal
  std::FILE* out = stderr;
  int terminal = -1;  // 1: a terminal, 0: not, -1: ask isatty(out)
};

class ProgressLine {
 public:
  // `what` names the items ("frames"); `total` 0 when unknown (a live camera).
  ProgressLine(std::string what, int64_t total, ProgressOptions options = {});
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // `done` items so far; prints when a line is due. The second form takes the time (seconds on any
  // steady clock), for tests.
  void Update(int64_t done);
  void Update(int64_t done, double now_s);
  // The last line (when anything was shown), ending a live bar with its newline. Idempotent.
  void Finish();

  // The text of one line, `elapsed_s` after the start.
  std::string Text(int64_t done, double elapsed_s) const;

 private:
  void Print(int64_t done, double now_s);

  std::string what_;
  int64_t total_;
  ProgressOptions options_;
  bool terminal_;
  bool enabled_;
  double start_s_ = -1, last_print_s_ = -1;
  int64_t done_ = 0;
  bool shown_ = false, finished_ = false;
};

}  // namespace lslam
