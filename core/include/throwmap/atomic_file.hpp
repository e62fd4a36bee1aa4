// Atomic file replacement: every file throwmap writes goes through here, so a crash, a full
// disk or a killed process leaves either the old file or the complete new one, never a torn
// one. The data goes to a temporary file in the target's directory (same file system, so the
// rename is atomic), is fsync'ed, renamed over the target, and the directory is fsync'ed so
// the rename itself survives a power cut. Every write and close is checked.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "throwmap/error.hpp"

namespace throwmap {

// A file could not be written (permissions, missing directory, disk full, I/O error). An
// InputError (the path is the caller's choice: the CLI exits 2, the server answers 4xx)
// unless a caller catches it first to classify a storage fault (e.g. its own data dir).
class FileWriteError : public InputError {
 public:
  FileWriteError(std::string field, const std::filesystem::path& path, const std::string& what, int error_number);
  const std::filesystem::path& path() const { return path_; }
  int error_number() const { return errno_; }  // errno of the failed call; 0 if none

 private:
  std::filesystem::path path_;
  int errno_ = 0;
};

// Streams a new version of `path`. Nothing is visible at `path` until commit(); without a
// commit (an exception, an early return) the temporary file is removed and the old file stays.
// A target that exists and is not a regular file (/dev/stdout, a FIFO) is written in place:
// it cannot be replaced by a rename, and a stream has no torn state to avoid.
// A symlink is followed: its target is replaced, the link stays.
class AtomicFile {
 public:
  // `field` names the input the path came from ("--out", "acm") in error messages.
  AtomicFile(const std::filesystem::path& path, std::string field);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // fsync, close, rename over the target, fsync the directory. Throws FileWriteError.
  void commit();

  const std::filesystem::path& path() const { return path_; }

 private:
  [[noreturn]] void fail(const std::string& what, int error_number);
  void discard() noexcept;

  std::filesystem::path path_;  // the target (symlinks resolved)
  std::filesystem::path tmp_;   // empty when writing in place
  std::string field_;
  int fd_ = -1;
  bool committed_ = false;
};

// Replaces `path` with `content` atomically (AtomicFile in one call).
void write_file_atomic(const std::filesystem::path& path, std::string_view content, const std::string& field);

// For files another program writes (ffmpeg): a fresh temporary path next to `path`, keeping its
// extension, and the commit that fsyncs it and renames it over `path` (removing it on failure).
std::filesystem::path temporary_path_for(const std::filesystem::path& path);
void commit_written_file(const std::filesystem::path& written, const std::filesystem::path& path, const std::string& field);

}  // namespace throwmap
