#include "throwmap/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace throwmap {

namespace {

std::atomic<unsigned long> temp_counter{0};

std::string describe_error(const std::string& what, int error_number) {
  return error_number != 0 ? what + ": " + std::strerror(error_number) : what;
}

// /dev/stdout, /dev/null, /proc/self/fd/N: streams, not files to replace (resolving
// /dev/stdout would rename over whatever the shell redirected it to, or fail on a pipe).
bool is_special_path(const std::filesystem::path& path) {
  const std::string s = path.lexically_normal().string();
  return s.rfind("/dev/", 0) == 0 || s.rfind("/proc/", 0) == 0;
}

std::filesystem::path parent_dir(const std::filesystem::path& path) {
  return path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
}

// The rename is durable only once the directory entry is on disk. Returns 0 or an errno.
int sync_directory(const std::filesystem::path& dir) {
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return 0;  // the file is complete and in place; only its durability is unknown
  const int rc = ::fsync(dfd);
  const int e = errno;
  ::close(dfd);
  // EINVAL: file systems that cannot sync a directory (the rename is then as durable as it gets).
  return rc != 0 && e != EINVAL ? e : 0;
}

}  // namespace

FileWriteError::FileWriteError(std::string field, const std::filesystem::path& path, const std::string& what,
                               int error_number)
    : InputError(std::move(field), describe_error(what + " '" + path.string() + "'", error_number)),
      path_(path),
      errno_(error_number) {}

AtomicFile::AtomicFile(const std::filesystem::path& path, std::string field) : path_(path), field_(std::move(field)) {
  if (path.empty()) throw FileWriteError(field_, path, "cannot write", ENOENT);
  struct stat st {};
  // stat follows symlinks: a link's target is what gets replaced (and what we copy the mode of).
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (is_special_path(path) || (exists && !S_ISREG(st.st_mode))) {
    if (exists && S_ISDIR(st.st_mode)) throw FileWriteError(field_, path, "cannot write", EISDIR);
    fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) fail("cannot open", errno);
    return;
  }
  std::error_code ec;
  if (std::filesystem::is_symlink(path, ec)) {
    const auto target = std::filesystem::weakly_canonical(path, ec);
    if (!ec) path_ = target;
  }
  tmp_ = temporary_path_for(path_);
  // 0666 less the umask, as a plain create would give; an existing file keeps its mode.
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int e = errno;
    tmp_.clear();
    fail("cannot create a file next to", e);
  }
  if (exists && ::fchmod(fd_, st.st_mode & 07777) != 0) fail("cannot set the mode of the new", errno);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
}

void AtomicFile::fail(const std::string& what, int error_number) {
  discard();
  throw FileWriteError(field_, path_, what, error_number);
}

void AtomicFile::write(const void* data, std::size_t size) {
  if (fd_ < 0) throw FileWriteError(field_, path_, "write after commit or failure to", 0);
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write", errno);
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

void AtomicFile::commit() {
  if (fd_ < 0) throw FileWriteError(field_, path_, "commit after commit or failure of", 0);
  if (tmp_.empty()) {  // in place (a stream): nothing to sync or rename
    const int rc = ::close(fd_);
    fd_ = -1;
    committed_ = true;
    if (rc != 0) throw FileWriteError(field_, path_, "cannot close", errno);
    return;
  }
  if (::fsync(fd_) != 0) fail("cannot flush to disk", errno);
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) fail("cannot close", errno);
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) fail("cannot move the new file into place at", errno);
  tmp_.clear();
  committed_ = true;
  if (const int e = sync_directory(parent_dir(path_)); e != 0)
    throw FileWriteError(field_, parent_dir(path_), "cannot flush the directory", e);
}

void write_file_atomic(const std::filesystem::path& path, std::string_view content, const std::string& field) {
  AtomicFile file(path, field);
  file.write(content);
  file.commit();
}

std::filesystem::path temporary_path_for(const std::filesystem::path& path) {
  // Hidden, unique per process and call; the extension kept for tools that pick a format by it.
  const std::string name = "." + path.stem().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                           std::to_string(temp_counter.fetch_add(1)) + path.extension().string();
  return parent_dir(path) / name;
}

void commit_written_file(const std::filesystem::path& written, const std::filesystem::path& path, const std::string& field) {
  auto fail = [&](const std::string& what, int e) {
    ::unlink(written.c_str());
    throw FileWriteError(field, path, what, e);
  };
  const int fd = ::open(written.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("cannot open the new version of", errno);
  const int rc = ::fsync(fd);
  const int e = errno;
  ::close(fd);
  if (rc != 0) fail("cannot flush to disk", e);
  if (::rename(written.c_str(), path.c_str()) != 0) fail("cannot move the new file into place at", errno);
  if (const int de = sync_directory(parent_dir(path)); de != 0)
    throw FileWriteError(field, parent_dir(path), "cannot flush the directory", de);
}

}  // namespace throwmap
