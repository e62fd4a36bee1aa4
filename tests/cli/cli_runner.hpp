// Runs the real `throwmap` binary as a child process: arguments, stdin, working directory
// and resource limits in; exit status (or the killing signal), stdout and stderr out.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace throwmap::test {

struct CliRun {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;
  bool timed_out = false;
  std::string out, err;
};

struct CliOptions {
  std::filesystem::path cwd;       // empty: the test's working directory
  std::string stdin_text;          // fed on stdin
  long file_size_limit = -1;       // RLIMIT_FSIZE in bytes (-1: unchanged)
  bool ignore_sigxfsz = true;      // false: exceeding the size limit kills the process
  long address_space_limit = -1;   // RLIMIT_AS in bytes (-1: unchanged)
  std::chrono::seconds timeout{300};
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

inline CliRun run_cli(const std::vector<std::string>& args, const CliOptions& o = {}) {
  namespace fs = std::filesystem;
  static int counter = 0;
  const fs::path io = fs::temp_directory_path() /
                      ("throwmap_cli_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  fs::create_directories(io);
  std::ofstream(io / "stdin", std::ios::binary) << o.stdin_text;
  std::vector<std::string> argv_s = {THROWMAP_CLI_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  const std::string in_p = (io / "stdin").string(), out_p = (io / "stdout").string(), err_p = (io / "stderr").string();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    if (!o.cwd.empty() && ::chdir(o.cwd.c_str()) != 0) ::_exit(126);
    const int in = ::open(in_p.c_str(), O_RDONLY);
    const int out = ::open(out_p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || err < 0) ::_exit(126);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    if (o.file_size_limit >= 0) {
      const rlimit l{static_cast<rlim_t>(o.file_size_limit), static_cast<rlim_t>(o.file_size_limit)};
      ::setrlimit(RLIMIT_FSIZE, &l);
    }
    if (o.address_space_limit >= 0) {
      const rlimit l{static_cast<rlim_t>(o.address_space_limit), static_cast<rlim_t>(o.address_space_limit)};
      ::setrlimit(RLIMIT_AS, &l);
    }
    ::signal(SIGXFSZ, o.ignore_sigxfsz ? SIG_IGN : SIG_DFL);  // ignored dispositions survive exec
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  CliRun r;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + o.timeout;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.out = slurp(io / "stdout");
  r.err = slurp(io / "stderr");
  fs::remove_all(io);
  return r;
}

inline std::string describe(const CliRun& r) {
  std::ostringstream s;
  s << "exit " << r.exit_code << (r.signal ? " signal " + std::to_string(r.signal) : "")
    << (r.timed_out ? " (timed out)" : "") << "\nstderr: " << r.err.substr(0, 2000)
    << "\nstdout: " << r.out.substr(0, 500);
  return s.str();
}

}  // namespace throwmap::test
