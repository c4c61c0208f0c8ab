#include "latentslam/io/flight_trial_read.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "latentslam/io/flight.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace fs = std::filesystem;

bool HasChecksummedSuperblock(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[9] = {};
  if (!in.read(head, sizeof head)) return false;
  return std::memcmp(head, "\x89HDF\r\n\x1a\n", 8) == 0 && static_cast<unsigned char>(head[8]) >= 2;
}

namespace {

// The child: read everything, report a DataError's message on `fd`, exit 0 (read) or 3 (refused).
[[noreturn]] void ReadAllAndExit(const fs::path& path, int fd) {
  int code = 0;
  std::string message;
  try {
    const FlightReader r(path, FlightReader::TrialRead::kSkip);
    const size_t batch = std::max<size_t>(1, (16u << 20) / r.frame_bytes());
    std::vector<uint8_t> frames(batch * r.frame_bytes());
    for (size_t first = 0; first < r.size(); first += batch)
      r.ReadFrames(first, std::min(batch, r.size() - first), frames.data());
  } catch (const DataError& e) {
    message = e.what();
    code = 3;
  } catch (const std::exception& e) {
    message = path.string() + ": " + e.what();
    code = 3;
  }
  for (size_t done = 0; done < message.size();) {
    const ssize_t n = ::write(fd, message.data() + done, message.size() - done);
    if (n <= 0) break;
    done += size_t(n);
  }
  ::_exit(code);  // no atexit handlers or destructors: the child shares the parent's state
}

}  // namespace

double TrialReadSeconds(double bytes) {
  if (const char* s = std::getenv("LSLAM_FLIGHT_PROBE_SECONDS")) {
    char* end = nullptr;
    const double v = std::strtod(s, &end);
    if (end != s && *end == '\0' && v > 0) return v;
  }
  return kTrialReadBaseSeconds + bytes / kTrialReadSlowBytesPerSecond;
}

void TrialReadInChildProcess(const fs::path& path, double seconds) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(path.string() + ": cannot create a pipe to check the flight");
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(path.string() + ": cannot fork to check the flight");
  }
  if (pid == 0) {
    ::close(fds[0]);
    // What the child's libraries print on their way down (glibc's "free(): invalid size" as it
    // aborts) is not the app's message: the parent reports the crash in one line.
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, STDERR_FILENO);
    ReadAllAndExit(path, fds[1]);
  }
  ::close(fds[1]);
  std::string message;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  bool finished = false;
  while (!finished) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, int(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    char buffer[4096];
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n > 0) message.append(buffer, size_t(n));
    finished = n == 0;  // the child closed its end: it has exited (or is exiting)
  }
  ::close(fds[0]);
  if (!finished) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    std::error_code ec;
    const double megabytes = double(fs::file_size(path, ec)) / 1e6;
    char limit[200];
    if (std::getenv("LSLAM_FLIGHT_PROBE_SECONDS") != nullptr) {
      std::snprintf(limit, sizeof limit, "%.1f s (set by LSLAM_FLIGHT_PROBE_SECONDS)", seconds);
    } else {
      std::snprintf(limit, sizeof limit, "%.1f s (the limit for its %.2f MB: %.0f s + 1 s per %.0f MB)", seconds,
                    ec ? 0.0 : megabytes, kTrialReadBaseSeconds, kTrialReadSlowBytesPerSecond / 1e6);
    }
    throw DataError(path.string() + ": libhdf5 did not finish reading it within " + limit +
                    ": its HDF5 structure is damaged (a flight without checksums)");
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  if (WIFSIGNALED(status)) {
    throw DataError(path.string() + ": libhdf5 crashed reading it (" + ::strsignal(WTERMSIG(status)) +
                    "): its HDF5 structure is damaged (a flight without checksums)");
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  throw DataError(message.empty() ? path.string() + ": cannot be read" : message);
}

}  // namespace lslam
