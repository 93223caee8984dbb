// Runs the built ripsnav binary for end-to-end tests: captured stdout/stderr, exit code, extra
// environment entries, and a per-test scratch folder. CliProcess is the one process runner
// (posix_spawn, no shell); run_cli is its run-to-completion form.
#pragma once
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

extern char** environ;

namespace ripsnav::test {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::filesystem::path scratch_dir(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::path(::testing::TempDir()) /
             (prefix + "_" + info->name() + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// How a CliProcess starts.
struct CliSpawn {
  std::vector<std::string> env;  // "K=V" entries; each replaces an inherited K
  std::string out = "/dev/null";  // stdout goes to this file (created or truncated)
  std::string err = "/dev/null";  // stderr likewise
  // Its own process group (as a shell job), so a group signal or the kill on timeout also
  // reaches the processes it starts (run --mode dds: the world and its agents).
  bool own_group = false;
};

// One started RIPSNAV_BINARY. Move-only; a process still running when its CliProcess goes away
// (e.g. a failed ASSERT) is killed with its group and reaped, so no test leaves orphans behind.
class CliProcess {
 public:
  CliProcess() = default;
  CliProcess(const std::vector<std::string>& args, const CliSpawn& how)
      : own_group_(how.own_group) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, how.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&fa, 2, how.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawnattr_t at;
    posix_spawnattr_init(&at);
    if (own_group_) {
      posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP);
      posix_spawnattr_setpgroup(&at, 0);
    }
    std::vector<std::string> all = {RIPSNAV_BINARY};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_store(how.env);
    std::vector<char*> envp;
    for (char** e = environ; *e != nullptr; ++e)
      if (!overridden(*e, env_store)) envp.push_back(*e);
    for (auto& e : env_store) envp.push_back(e.data());
    envp.push_back(nullptr);
    const int rc = posix_spawn(&pid_, RIPSNAV_BINARY, &fa, &at, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    if (rc != 0) {
      pid_ = -1;
      ADD_FAILURE() << "posix_spawn failed: " << rc;
    }
  }
  CliProcess(CliProcess&& o) noexcept
      : pid_(std::exchange(o.pid_, -1)), own_group_(o.own_group_), code_(o.code_) {}
  CliProcess& operator=(CliProcess&& o) noexcept {
    if (this != &o) {
      kill();
      pid_ = std::exchange(o.pid_, -1);
      own_group_ = o.own_group_;
      code_ = o.code_;
    }
    return *this;
  }
  CliProcess(const CliProcess&) = delete;
  CliProcess& operator=(const CliProcess&) = delete;
  ~CliProcess() { kill(); }

  // The process id, or -1 when it could not be started.
  pid_t pid() const { return pid_; }

  // ::kill(pid, sig), or ::kill(-pid, sig) for the whole group (own_group only); its result.
  int signal(int sig, bool whole_group = false) const {
    if (pid_ <= 0 || code_) return -1;
    return ::kill(whole_group && own_group_ ? -pid_ : pid_, sig);
  }

  // The exit code once it has ended (-1 after a signal), std::nullopt while it runs.
  std::optional<int> poll() {
    if (pid_ > 0 && !code_) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) code_ = code_of(status);
    }
    return code_;
  }

  // Waits for the end; its exit code (-1 after a signal or when it never started).
  int wait() {
    if (pid_ > 0 && !code_) {
      int status = 0;
      waitpid(pid_, &status, 0);
      code_ = code_of(status);
    }
    return code_.value_or(-1);
  }

  // Waits at most `timeout`; past it the process (its group when own_group) gets SIGKILL, is
  // reaped, and the answer is std::nullopt.
  std::optional<int> wait_for(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!poll()) {
      if (pid_ <= 0) return -1;
      if (std::chrono::steady_clock::now() > deadline) {
        kill();
        return std::nullopt;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return code_;
  }

  // SIGKILL to a still running process (its group when own_group), then reaps it.
  void kill() {
    if (pid_ <= 0 || code_) return;
    ::kill(own_group_ ? -pid_ : pid_, SIGKILL);
    wait();
  }

 private:
  static int code_of(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }
  static bool overridden(const char* entry, const std::vector<std::string>& env) {
    const std::string e(entry);
    for (const std::string& o : env) {
      const auto eq = o.find('=');
      if (eq != std::string::npos && e.compare(0, eq + 1, o, 0, eq + 1) == 0) return true;
    }
    return false;
  }

  pid_t pid_ = -1;
  bool own_group_ = false;
  std::optional<int> code_;
};

// Runs RIPSNAV_BINARY with args to completion; env entries ("K=V") are added to the environment
// (replacing an inherited K). stdout and stderr are kept in scratch/stdout.txt and stderr.txt.
inline CliResult run_cli(const std::filesystem::path& scratch, const std::vector<std::string>& args,
                         const std::vector<std::string>& env = {}) {
  CliSpawn how;
  how.env = env;
  how.out = (scratch / "stdout.txt").string();
  how.err = (scratch / "stderr.txt").string();
  CliProcess p(args, how);
  CliResult r;
  if (p.pid() <= 0) return r;
  r.exit_code = p.wait();
  r.out = slurp(how.out);
  r.err = slurp(how.err);
  return r;
}

}  // namespace ripsnav::test
