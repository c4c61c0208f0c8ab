#include "latentslam/util/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace lslam {
namespace {

std::runtime_error IoError(const std::filesystem::path& path, const char* what) {
  return std::runtime_error(path.string() + ": " + what + ": " + std::strerror(errno));
}

void SyncFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path, "cannot open for fsync");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw IoError(path, "fsync failed");
}

}  // namespace

std::filesystem::path TemporaryPathFor(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return tmp;
}

void CommitFile(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::error_code ec;
  try {
    SyncFile(from);
  } catch (...) {
    std::filesystem::remove(from, ec);
    throw;
  }
  std::filesystem::rename(from, to, ec);
  if (ec) {
    std::filesystem::remove(from, ec);
    throw std::runtime_error(to.string() + ": cannot rename temporary file into place");
  }
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents) {
  const std::filesystem::path tmp = TemporaryPathFor(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(path, "cannot create");
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const auto err = IoError(path, "write failed");
      ::close(fd);
      ::unlink(tmp.c_str());
      throw err;
    }
    written += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    const auto err = IoError(path, "cannot close");
    ::unlink(tmp.c_str());
    throw err;
  }
  CommitFile(tmp, path);
}

StreamedFile::StreamedFile(const std::filesystem::path& path) : path_(path), tmp_(TemporaryPathFor(path)) {
  file_ = std::fopen(tmp_.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error(tmp_.string() + ": cannot create");
}

StreamedFile::~StreamedFile() {
  if (file_ == nullptr) return;
  std::fclose(file_);
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

void StreamedFile::Commit() {
  std::fclose(file_);
  file_ = nullptr;
  CommitFile(tmp_, path_);
}

}  // namespace lslam
