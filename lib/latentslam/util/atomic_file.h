// Writing outputs so that a reader never sees a half-written file: write a temporary file in the
// same directory, flush it to disk, then rename it over the destination.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace lslam {

// Writes `contents` to `path` atomically. Throws std::runtime_error naming the path on failure;
// on failure nothing is left behind (neither the temporary nor a partial `path`).
void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

// The temporary name used while `path` is being written: same directory, so the final rename
// stays within one file system. Unique per process and call.
std::filesystem::path TemporaryPathFor(const std::filesystem::path& path);

// Renames `from` onto `to` atomically, after flushing `from` to disk.
void CommitFile(const std::filesystem::path& from, const std::filesystem::path& to);

// A file written as a stream (rows appended during a run) under its temporary name, renamed into
// place by Commit(). Destroyed without Commit() it removes the temporary: nothing is left.
class StreamedFile {
 public:
  // Throws std::runtime_error naming the temporary when it cannot be created.
  explicit StreamedFile(const std::filesystem::path& path);
  ~StreamedFile();
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;

  std::FILE* get() const { return file_; }
  void Commit();

 private:
  std::filesystem::path path_, tmp_;
  std::FILE* file_ = nullptr;
};

}  // namespace lslam
