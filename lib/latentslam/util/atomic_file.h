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

// Every temporary this process has open (being written, not yet renamed) is listed where a
// signal handler can reach it: RemoveTemporariesNow() unlinks them all and is async-signal-safe
// (for a second Ctrl-C that must exit at once and leave nothing half-written).
void RemoveTemporariesNow();

// TemporaryPathFor's names, "<file>.tmp-<pid>-<n>", as a regex: group 1 the file's name, group 2
// the writer's pid.
inline constexpr const char* kTemporaryNamePattern = R"((.*)\.tmp-([0-9]{1,9})-[0-9]+)";

// Removes the entries of `dir` (files or folders) whose names match `pattern` where group
// `pid_group` is the pid of a process that no longer runs, e.g. after a kill -9; returns how many.
// Those of live processes (and of this one) are kept.
int RemoveEntriesOfDeadWriters(const std::filesystem::path& dir, const char* pattern, int pid_group);

// The temporaries in `dir` (kTemporaryNamePattern) left by processes that no longer run.
int RemoveStaleTemporaries(const std::filesystem::path& dir);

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
  int slot_ = -1;  // where RemoveTemporariesNow() finds tmp_
};

}  // namespace lslam
