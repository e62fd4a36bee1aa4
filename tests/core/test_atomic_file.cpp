#include "throwmap/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace throwmap {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("throwmap_test_atomic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Entries of `dir` other than the named ones: leftover temporary files.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AtomicFile, WritesAndReplacesWithoutLeavingTemporaries) {
  const fs::path d = temp_dir("replace");
  write_file_atomic(d / "a.json", "first\n", "--out");
  EXPECT_EQ(read_all(d / "a.json"), "first\n");
  write_file_atomic(d / "a.json", "second", "--out");
  EXPECT_EQ(read_all(d / "a.json"), "second");
  EXPECT_EQ(entries(d), std::vector<std::string>{"a.json"});
  fs::remove_all(d);
}

TEST(AtomicFile, KeepsTheModeOfTheFileItReplaces) {
  const fs::path d = temp_dir("mode");
  write_file_atomic(d / "x", "1", "--out");
  ASSERT_EQ(::chmod((d / "x").c_str(), 0640), 0);
  write_file_atomic(d / "x", "2", "--out");
  struct stat st {};
  ASSERT_EQ(::stat((d / "x").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  fs::remove_all(d);
}

TEST(AtomicFile, NothingVisibleBeforeCommitAndNothingLeftWithoutIt) {
  const fs::path d = temp_dir("uncommitted");
  write_file_atomic(d / "m.srm", "old", "--out");
  {
    AtomicFile f(d / "m.srm", "--out");
    f.write("new content, never committed");
    EXPECT_EQ(read_all(d / "m.srm"), "old");
  }  // destroyed without commit (as on an exception)
  EXPECT_EQ(read_all(d / "m.srm"), "old");
  EXPECT_EQ(entries(d), std::vector<std::string>{"m.srm"});
  fs::remove_all(d);
}

TEST(AtomicFile, AFailedWriteKeepsTheOldFileWhole) {
  // A file-size limit makes write() fail with EFBIG part way (as a full disk would), for
  // root too (a read-only directory does not stop root).
  const fs::path d = temp_dir("efbig");
  write_file_atomic(d / "acm.json", "the old, complete file\n", "acm");
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit old_limit{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  rlimit limit = old_limit;
  limit.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
  std::string error;
  try {
    write_file_atomic(d / "acm.json", std::string(100000, 'x'), "acm");
  } catch (const FileWriteError& e) {
    error = e.what();
    EXPECT_EQ(e.field(), "acm");
    EXPECT_EQ(e.error_number(), EFBIG);
  }
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old_limit), 0);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(error.find("acm.json"), std::string::npos) << error;
  EXPECT_EQ(read_all(d / "acm.json"), "the old, complete file\n");
  EXPECT_EQ(entries(d), std::vector<std::string>{"acm.json"});
  fs::remove_all(d);
}

TEST(AtomicFile, UnwritablePlacesAreInputErrors) {
  const fs::path d = temp_dir("unwritable");
  write_file_atomic(d / "file", "x", "--out");
  // Missing directory, a file as the directory, a directory as the target.
  for (const fs::path& p : {d / "missing" / "out.json", d / "file" / "out.json", d}) {
    try {
      write_file_atomic(p, "data", "--out");
      ADD_FAILURE() << "writing " << p << " did not fail";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "--out");
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(read_all(d / "file"), "x");
  fs::remove_all(d);
}

TEST(AtomicFile, FollowsSymlinksAndWritesStreamsInPlace) {
  const fs::path d = temp_dir("links");
  write_file_atomic(d / "real.json", "old", "--out");
  fs::create_symlink("real.json", d / "link.json");
  write_file_atomic(d / "link.json", "new", "--out");
  EXPECT_TRUE(fs::is_symlink(d / "link.json"));
  EXPECT_EQ(read_all(d / "real.json"), "new");
  // A character device is written, not replaced; its errors still surface.
  write_file_atomic("/dev/null", "discarded", "--out");
  try {
    write_file_atomic("/dev/full", "no space", "--out");
    ADD_FAILURE() << "/dev/full accepted a write";
  } catch (const FileWriteError& e) {
    EXPECT_EQ(e.error_number(), ENOSPC);
  }
  fs::remove_all(d);
}

TEST(AtomicFile, TemporaryPathsStayInTheDirectoryAndKeepTheExtension) {
  const fs::path a = temporary_path_for("out/throw.gif");
  const fs::path b = temporary_path_for("out/throw.gif");
  EXPECT_NE(a, b);
  EXPECT_EQ(a.parent_path(), fs::path("out"));
  EXPECT_EQ(a.extension(), ".gif");
  EXPECT_EQ(a.filename().string().front(), '.');
}

TEST(AtomicFile, CommitWrittenFileMovesAnotherProgramsOutputIntoPlace) {
  const fs::path d = temp_dir("commit_written");
  write_file_atomic(d / "v.mp4", "old video", "--video");
  const fs::path partial = temporary_path_for(d / "v.mp4");
  std::ofstream(partial) << "new video";
  commit_written_file(partial, d / "v.mp4", "--video");
  EXPECT_EQ(read_all(d / "v.mp4"), "new video");
  EXPECT_EQ(entries(d), std::vector<std::string>{"v.mp4"});
  // A missing partial file (the tool wrote nothing) is an error, the old file stays.
  write_file_atomic(d / "w.mp4", "kept", "--video");
  EXPECT_THROW(commit_written_file(temporary_path_for(d / "w.mp4"), d / "w.mp4", "--video"), FileWriteError);
  EXPECT_EQ(read_all(d / "w.mp4"), "kept");
  fs::remove_all(d);
}

}  // namespace
}  // namespace throwmap
