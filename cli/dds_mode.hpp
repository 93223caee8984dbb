// The DDS mode of `ripsnav run` (--mode dds) and `ripsnav agent`: `ripsnav run` starts the world,
// the executable ripsnav-world next to it (cli/world_main.cpp: coordination/dds/dds_planner.hpp,
// no planner linked), which starts K agent processes (`ripsnav agent`), each hosting robots i
// with i % K == its index (round-robin: neighbours sit in different processes, so most protocol
// traffic really crosses DDS).
#pragma once
#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "maps/scenario.hpp"

namespace ripsnav::cli {

inline constexpr bool kHaveDds =
#ifdef RIPSNAV_HAS_DDS
    true;
#else
    false;
#endif

// InputError naming `option` when this build has no Cyclone DDS.
void require_dds(const char* option);

struct DdsRunOptions {
  int processes = 2;
  int domain = 0;
  std::string config;          // --dds-config
  double window_ms = 100.0;    // discovery window (wall ms) of the agents
  double step_timeout_s = 20;  // a step without decision is cancelled
  std::string inject_delay;    // --dds-inject-delay (agents' extra delay per message, wall ms)
  std::string discovery = "wait";  // --dds-discovery
};

// `name` in the directory of this executable (ripsnav and ripsnav-world find each other so).
std::string sibling_binary(const std::string& name);
// Starts program with args (program not included); its stdout and stderr go to log_path.
pid_t spawn_logged(const std::string& program, const std::vector<std::string>& args,
                   const std::string& log_path);

// The robots of process p of k for a team of n (round-robin).
std::vector<int> robots_of_process(int n, int k, int p);

// The agent children of one run. The destructor stops and reaps whatever is still running:
// no orphan on any path (exceptions included).
class AgentProcesses {
 public:
  AgentProcesses() = default;
  ~AgentProcesses();
  AgentProcesses(const AgentProcesses&) = delete;
  AgentProcesses& operator=(const AgentProcesses&) = delete;

  // Starts one `ripsnav` (next to this executable) with these arguments; output to log_path.
  void start(const std::vector<std::string>& args, const std::string& log_path);
  // Reaps exited children without blocking; true when one of them has exited (any reason)
  // since the start. The first such child's description in died().
  bool poll();
  const std::string& died() const { return died_; }
  // Latched by the world when a death interrupted the mission (not the exits after QUIT).
  void mark_lost() { lost_ = true; }
  bool lost() const { return lost_; }
  // Waits up to grace_ms for every child to exit by itself, then SIGKILLs and reaps the rest.
  // Returns the number that had to be killed.
  int stop(double grace_ms);
  // stop(grace_ms), then forgets these children (their exits are no death): a new team follows.
  void retire(double grace_ms);

 private:
  struct Child {
    pid_t pid = -1;
    int index = 0;
    bool reaped = false;
  };
  void reaped(Child& c, int status);
  std::vector<Child> children_;
  std::string died_;
  bool lost_ = false;
};

}  // namespace ripsnav::cli
