// The agent processes of `ripsnav run --mode dds`, as the world process (ripsnav-world) starts,
// watches and reaps them; no planner code here (the world links none).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "cli/dds_mode.hpp"
#include "maps/input_error.hpp"

namespace ripsnav::cli {

std::string sibling_binary(const std::string& name) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot read /proc/self/exe: " + ec.message());
  return (self.parent_path() / name).string();
}

pid_t spawn_logged(const std::string& program, const std::vector<std::string>& args,
                   const std::string& log_path) {
  std::vector<std::string> all{program};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + program + ": " + std::strerror(rc));
  return pid;
}

void require_dds(const char* option) {
  if (!kHaveDds)
    throw InputError(option, "this ripsnav was built without Cyclone DDS (RIPSNAV_WITH_DDS=OFF)");
}

std::vector<int> robots_of_process(int n, int k, int p) {
  std::vector<int> out;
  for (int i = p; i < n; i += k) out.push_back(i);
  return out;
}

// ---- children -------------------------------------------------------------------------------

AgentProcesses::~AgentProcesses() { stop(0); }

void AgentProcesses::start(const std::vector<std::string>& args, const std::string& log_path) {
  Child c;
  c.index = static_cast<int>(children_.size());
  c.pid = spawn_logged(sibling_binary("ripsnav"), args, log_path);
  children_.push_back(c);
}

void AgentProcesses::reaped(Child& c, int status) {
  c.reaped = true;
  if (!died_.empty()) return;
  std::string how = WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                    : WIFSIGNALED(status) ? std::string("was killed by signal ") +
                                                std::to_string(WTERMSIG(status))
                                          : std::string("stopped");
  died_ = "agent process " + std::to_string(c.index) + " (pid " + std::to_string(c.pid) + ") " + how;
}

bool AgentProcesses::poll() {
  for (Child& c : children_) {
    if (c.reaped) continue;
    int status = 0;
    const pid_t got = waitpid(c.pid, &status, WNOHANG);
    if (got == c.pid) reaped(c, status);
  }
  return !died_.empty();
}

int AgentProcesses::stop(double grace_ms) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(grace_ms);
  for (;;) {
    poll();
    bool running = false;
    for (const Child& c : children_) running = running || !c.reaped;
    if (!running) return 0;
    if (std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  int killed = 0;
  for (Child& c : children_) {
    if (c.reaped) continue;
    ::kill(c.pid, SIGKILL);
    int status = 0;
    pid_t got = -1;
    do {
      got = waitpid(c.pid, &status, 0);
    } while (got < 0 && errno == EINTR);
    c.reaped = true;  // SIGKILL cannot be ignored: the wait returns (or ECHILD: already gone)
    ++killed;
  }
  return killed;
}

void AgentProcesses::retire(double grace_ms) {
  stop(grace_ms);
  children_.clear();
  died_.clear();
}

}  // namespace ripsnav::cli
