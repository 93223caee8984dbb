// `ripsnav run --mode dds`: agent processes over Cyclone DDS give the decentralized mode's
// missions byte for byte; a killed agent or SIGINT ends the run without hanging or orphans.
// Built only with Cyclone DDS (its own executable, each test with a TIMEOUT). As root every test
// runs in a private network namespace with only loopback up, and each uses its own DDS domain.
#include <gtest/gtest.h>
#include <net/if.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_runner.hpp"

namespace ripsnav::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kPreset = std::string(RIPSNAV_SOURCE_DIR) + "/maps/presets/thesis-dense.yaml";

// Private network namespace with only loopback up (root only), as dds_transport_test does.
bool enter_loopback_netns() {
  if (::geteuid() != 0) return false;
  if (::unshare(CLONE_NEWNET) != 0) return false;
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
  bool ok = ::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP);
  ok = ok && ::ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
  ::close(fd);
  return ok;
}

// Children of `parent` (from /proc), with their command lines.
std::vector<std::pair<pid_t, std::string>> children_of(pid_t parent) {
  std::vector<std::pair<pid_t, std::string>> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream st(e.path() / "stat");
    std::string stat;
    std::getline(st, stat);
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent) continue;
    std::ifstream cl(e.path() / "cmdline");
    std::string cmd((std::istreambuf_iterator<char>(cl)), std::istreambuf_iterator<char>());
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    out.push_back({static_cast<pid_t>(std::stoi(name)), cmd});
  }
  return out;
}

// The agent processes of a run: the children of its world process (ripsnav-world, the run's
// only child).
std::vector<std::pair<pid_t, std::string>> agents_of(pid_t run) {
  for (const auto& [pid, cmd] : children_of(run))
    if (cmd.find("ripsnav-world") != std::string::npos) return children_of(pid);
  return {};
}

bool alive_agent(pid_t pid) {
  std::ifstream cl("/proc/" + std::to_string(pid) + "/cmdline");
  std::string cmd((std::istreambuf_iterator<char>(cl)), std::istreambuf_iterator<char>());
  return cmd.find("agent") != std::string::npos;
}

std::size_t lines(const fs::path& p) {
  const std::string s = slurp(p);
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

class DdsRunCli : public ::testing::Test {
 protected:
  void SetUp() override {
    netns_ = enter_loopback_netns();
    std::printf("[ network ] %s\n", netns_ ? "private network namespace, loopback only" : "host loopback");
    dir_ = scratch_dir("dds_run_cli");
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  json mission(const std::string& name, std::vector<std::string> args) {
    const fs::path out = dir_ / name;
    args.insert(args.begin(), "run");
    args.insert(args.end(), {"--out", out.string(), "--quiet"});
    const CliResult r = run_cli(dir_, args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, out.string() + "\n");
    return json::parse(slurp(out / "summary.json"));
  }
  void expect_check_clean(const std::string& name) {
    const CliResult r = run_cli(dir_, {"check", (dir_ / name).string()});
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  }

  // Starts a long dds mission in the background; waits until it has recorded `steps` steps.
  // Its own process group (as a shell job): a group SIGINT reaches it and its agents only, and
  // a kill on timeout takes the agents along.
  CliProcess start_long(const std::string& name, int domain, int processes, std::size_t steps) {
    const fs::path out = dir_ / name;
    CliSpawn how;
    how.err = (dir_ / (name + ".stderr")).string();
    how.own_group = true;
    CliProcess run({"run", kPreset, "--robots", "12", "--max-steps", "400", "--mode", "dds",
                    "--processes", std::to_string(processes), "--dds-domain",
                    std::to_string(domain), "--out", out.string(), "--quiet"},
                   how);
    if (run.pid() <= 0) return {};
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (lines(out / "steps.csv") < steps + 1) {  // + header
      if (run.poll()) {
        ADD_FAILURE() << "the run ended early: " << slurp(how.err);
        return {};
      }
      if (Clock::now() > deadline) {
        run.kill();
        ADD_FAILURE() << "the run recorded no steps within 60 s";
        return {};
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return run;
  }
  // Waits (bounded) for the run to exit; its exit code, or -1 when it had to be killed (with
  // its process group).
  static int finish(CliProcess& run) {
    const std::optional<int> code = run.wait_for(std::chrono::seconds(30));
    if (!code) {
      ADD_FAILURE() << "the run did not end within 30 s";
      return -1;
    }
    return *code;
  }

  bool netns_ = false;
  fs::path dir_;
};

// The acceptance case: the same scenario and seed, 12 robots in two agent processes (robots
// round-robin, so most neighbours talk across processes) give the in-process decentralized
// mission byte for byte.
TEST_F(DdsRunCli, TwoAgentProcessesGiveTheDecentralizedTrajectory) {
  const std::vector<std::string> base = {kPreset, "--robots", "12", "--max-steps", "15"};
  std::vector<std::string> dec = base, dds = base;
  dec.insert(dec.end(), {"--mode", "decentralized"});
  // A wide discovery window: a process descheduled for longer than the window (a loaded CI
  // machine) makes a step cancelled, which is safe but would add a step to the trajectory.
  dds.insert(dds.end(), {"--mode", "dds", "--processes", "2", "--dds-domain", "41", "--window-ms", "400"});
  const json d = mission("dec", dec);
  const json x = mission("dds", dds);
  EXPECT_EQ(slurp(dir_ / "dds" / "trajectory.csv"), slurp(dir_ / "dec" / "trajectory.csv"));
  EXPECT_EQ(slurp(dir_ / "dds" / "paths.csv"), slurp(dir_ / "dec" / "paths.csv"));
  EXPECT_GT(lines(dir_ / "dds" / "trajectory.csv"), 12u);  // robots moved
  EXPECT_EQ(x["mode"], "dds");
  EXPECT_EQ(x["status"], d["status"]);
  EXPECT_EQ(x["steps"], d["steps"]);
  EXPECT_EQ(x["cancelled_steps"], 0);
  EXPECT_GT(x["messages_per_robot_per_step"].get<double>(), 5.0);
  EXPECT_TRUE(fs::exists(dir_ / "dds" / "agent-0.log"));
  EXPECT_TRUE(fs::exists(dir_ / "dds" / "agent-1.log"));
  expect_check_clean("dds");
}

// Injected random delays in the agent processes (every message handed over 0..2 ms late, so
// arrivals reorder across senders) with a window far below the delays: discovery waits for the
// HELLO of every robot in range, so no step is refused and the mission is the decentralized one.
TEST_F(DdsRunCli, InjectedDelaysKeepTheDecentralizedTrajectory) {
  struct Case {
    const char* name;
    const char* robots;
    const char* processes;
    const char* steps;
    const char* domain;
  };
  for (const Case& c : {Case{"d12", "12", "3", "15", "46"}, Case{"d20", "20", "4", "10", "47"}}) {
    const std::vector<std::string> base = {kPreset, "--robots", c.robots, "--max-steps", c.steps};
    std::vector<std::string> dec = base, dds = base;
    dec.insert(dec.end(), {"--mode", "decentralized"});
    dds.insert(dds.end(), {"--mode", "dds", "--processes", c.processes, "--dds-domain", c.domain,
                           "--window-ms", "0.01", "--dds-inject-delay", "uniform:0:2"});
    const std::string n = c.name;
    const json d = mission(n + "dec", dec);
    const json x = mission(n + "dds", dds);
    EXPECT_TRUE(slurp(dir_ / (n + "dds") / "trajectory.csv") == slurp(dir_ / (n + "dec") / "trajectory.csv")) << n;
    EXPECT_TRUE(slurp(dir_ / (n + "dds") / "paths.csv") == slurp(dir_ / (n + "dec") / "paths.csv")) << n;
    EXPECT_GT(lines(dir_ / (n + "dds") / "paths.csv"), 1u) << n;  // robots moved
    EXPECT_EQ(x["cancelled_steps"], 0) << n;
    EXPECT_EQ(x["steps"], d["steps"]) << n;
    expect_check_clean(n + "dds");
  }
}

// Scenario events: a failure, an insertion (the team restarts with its new roster) and a goal
// change (GOAL to every agent) give the decentralized mission byte for byte.
TEST_F(DdsRunCli, ScenarioEventsGiveTheDecentralizedTrajectory) {
  const std::string head =
      "dim: 2\nmap: {builtin: thesis-free, seed: 1}\nradius: 10\ndelta: 1.5\n"
      "robots: {count: 10, radius: 1.0, start: [0, 0], seed: 2}\n"
      "goal: {position: [0, 70], radius: auto}\nheuristic: geodesic\nmax_steps: 14\nevents:\n";
  struct Case {
    const char* name;
    const char* events;
    const char* domain;
    const char* expect;  // in events.jsonl
  };
  for (const Case& c : {Case{"fail", "  - fail: {step: 4, count: 2}\n", "48", R"({"event":"fail","step":4,)"},
                        Case{"insert", "  - insert: {step: 4, count: 3}\n", "49", R"({"event":"insert","step":4,"robots":[10,11,12],)"},
                        Case{"goal", "  - goal: {step: 4, position: [40, 60]}\n", "50", R"({"event":"goal","step":4,)"}}) {
    const std::string n = c.name;
    const fs::path yaml = dir_ / (n + ".yaml");
    std::ofstream(yaml) << head << c.events;
    const json d = mission(n + "dec", {yaml.string(), "--mode", "decentralized"});
    const json x = mission(n + "dds", {yaml.string(), "--mode", "dds", "--processes", "2",
                                       "--dds-domain", c.domain, "--window-ms", "5"});
    EXPECT_TRUE(slurp(dir_ / (n + "dds") / "trajectory.csv") == slurp(dir_ / (n + "dec") / "trajectory.csv")) << n;
    EXPECT_TRUE(slurp(dir_ / (n + "dds") / "paths.csv") == slurp(dir_ / (n + "dec") / "paths.csv")) << n;
    EXPECT_NE(slurp(dir_ / (n + "dds") / "events.jsonl").find(c.expect), std::string::npos) << n;
    EXPECT_EQ(x["status"], d["status"]) << n;
    EXPECT_EQ(x["robots"], d["robots"]) << n;
    EXPECT_EQ(x["goal"], d["goal"]) << n;
    EXPECT_EQ(x["cancelled_steps"], 0) << n;
    expect_check_clean(n + "dds");
  }
  // The team that follows a change is a new set of agent processes with its own logs.
  EXPECT_TRUE(fs::exists(dir_ / "faildds" / "agent-1-1.log"));
}

// A failing articulation robot splits the team: the mission ends `partitioned` as in the
// decentralized mode (the line of five, 8 apart, after one step: robot 1 is a cut vertex).
TEST_F(DdsRunCli, FailureOfABridgeRobotEndsPartitioned) {
  std::ofstream(dir_ / "line.csv") << "x,y\n0,0\n8,0\n16,0\n24,0\n32,0\n";
  std::ofstream(dir_ / "part.yaml")
      << "dim: 2\nmap: {builtin: thesis-free, seed: 1}\nradius: 10\ndelta: 1.5\n"
         "robots: {positions: line.csv, radius: 1.0}\ngoal: {position: [16, 200], radius: auto}\n"
         "heuristic: euclidean\nmax_steps: 50\nevents:\n  - fail: {step: 2, robots: [1]}\n";
  const std::string yaml = (dir_ / "part.yaml").string();
  const json d = mission("partdec", {yaml, "--mode", "decentralized"});
  const json x = mission("partdds", {yaml, "--mode", "dds", "--processes", "2", "--dds-domain", "51",
                                     "--window-ms", "5"});
  EXPECT_EQ(d["status"], "partitioned");
  EXPECT_EQ(x["status"], "partitioned");
  EXPECT_EQ(x["steps"], 2);
  EXPECT_EQ(d["steps"], 2);
  EXPECT_TRUE(slurp(dir_ / "partdds" / "trajectory.csv") == slurp(dir_ / "partdec" / "trajectory.csv"));
  EXPECT_NE(slurp(dir_ / "partdds" / "events.jsonl").find(R"("event":"partitioned")"), std::string::npos);
  expect_check_clean("partdds");
}

// SIGKILL of one agent process mid-mission: the waiting step is cancelled, the run ends
// `interrupted` with one error line naming the process, the other agents are stopped and reaped,
// and what was recorded before still passes the certificate.
TEST_F(DdsRunCli, KilledAgentProcessEndsTheRunCleanly) {
  CliProcess run = start_long("kill", 42, 3, 3);
  ASSERT_GT(run.pid(), 0);
  const auto kids = agents_of(run.pid());
  ASSERT_EQ(kids.size(), 3u);
  pid_t victim = -1;
  for (const auto& [pid, cmd] : kids)
    if (cmd.find("--process-index 1 ") != std::string::npos) victim = pid;
  ASSERT_GT(victim, 0);
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  EXPECT_EQ(finish(run), 1);
  const std::string err = slurp(dir_ / "kill.stderr");
  EXPECT_NE(err.find("agent process 1 (pid " + std::to_string(victim) + ") was killed by signal 9"),
            std::string::npos)
      << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;  // --quiet: the error only
  for (const auto& [pid, cmd] : kids) EXPECT_FALSE(alive_agent(pid)) << cmd;
  const json s = json::parse(slurp(dir_ / "kill" / "summary.json"));
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_GE(s["cancelled_steps"].get<int>(), 1);
  expect_check_clean("kill");
}

// SIGINT to the run process only, and to its whole process group (a terminal's Ctrl-C): the
// step is cancelled, QUIT stops the agents, the run ends `interrupted` with exit 0 (no "agent
// died" error: the agents leave SIGINT to the world).
TEST_F(DdsRunCli, SigintStopsTheTeam) {
  for (const bool group : {false, true}) {
    const std::string name = group ? "int_group" : "int";
    CliProcess run = start_long(name, group ? 44 : 43, 2, 2);
    ASSERT_GT(run.pid(), 0);
    const auto kids = agents_of(run.pid());
    ASSERT_EQ(kids.size(), 2u);
    ASSERT_EQ(run.signal(SIGINT, group), 0);
    EXPECT_EQ(finish(run), 0) << name << ": " << slurp(dir_ / (name + ".stderr"));
    EXPECT_EQ(slurp(dir_ / (name + ".stderr")).find("agent process"), std::string::npos) << name;
    for (const auto& [pid, cmd] : kids) EXPECT_FALSE(alive_agent(pid)) << cmd;
    const json s = json::parse(slurp(dir_ / name / "summary.json"));
    EXPECT_EQ(s["status"], "interrupted") << name;
    expect_check_clean(name);
  }
}

// The wall-time window (--dds-discovery window) far below the DDS latency: robots hear HELLOs
// after their FLAGS and refuse every step. Each refusal reaches the world, which cancels the step at once (with a step
// timeout of 100 s, six steps would outlast the test's 120 s TIMEOUT otherwise); nobody moves.
TEST_F(DdsRunCli, RefusedStepsAreCancelledAtOnce) {
  const json s = mission("refused", {kPreset, "--robots", "12", "--max-steps", "6", "--mode", "dds",
                                     "--processes", "3", "--dds-domain", "45", "--window-ms",
                                     "0.01", "--dds-discovery", "window", "--step-timeout", "100"});
  EXPECT_EQ(s["cancelled_steps"], 6);
  EXPECT_EQ(s["steps"], 6);
  EXPECT_EQ(s["status"], "max_steps");
  EXPECT_EQ(s["makespan_s"], 0);
  expect_check_clean("refused");
}

// The process that owns the physics links no planner: ripsnav-world defines the DDS world
// (DdsPlanner) and none of Planner, Agent, DecentralizedPlanner, SimNetwork, which ripsnav does.
std::string defined_symbols(const std::string& binary) {
  std::string out;
  FILE* p = ::popen(("nm -C --defined-only " + binary + " 2>/dev/null").c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  ::pclose(p);
  return out;
}

TEST_F(DdsRunCli, WorldBinaryHasNoPlannerOrAgent) {
  const std::string world = defined_symbols(RIPSNAV_WORLD_BINARY);
  const std::string full = defined_symbols(RIPSNAV_BINARY);
  ASSERT_NE(world.find("ripsnav::DdsPlanner<2>::plan"), std::string::npos) << "nm found no symbols";
  EXPECT_NE(world.find("ripsnav::run_mission<2>"), std::string::npos);
  for (const char* s : {"ripsnav::Planner<", "ripsnav::Agent<", "ripsnav::DecentralizedPlanner<",
                        "ripsnav::SimNetwork::"}) {
    EXPECT_NE(full.find(s), std::string::npos) << s << " (the pattern must match in ripsnav)";
    EXPECT_EQ(world.find(s), std::string::npos) << s << " is linked into ripsnav-world";
  }
}

TEST_F(DdsRunCli, BadDdsOptionsAreOneLineExitTwo) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"run", kPreset, "--robots", "4", "--mode", "dds", "--processes", "5"},
        std::vector<std::string>{"run", kPreset, "--robots", "4", "--mode", "dds", "--processes", "0"},
        std::vector<std::string>{"agent", "--id", "7", "--robots", "4"},
        std::vector<std::string>{"agent", "--robots", "4"},
        std::vector<std::string>{"run", kPreset, "--robots", "4", "--mode", "dds", "--dds-inject-delay", "uniform:2:1"},
        std::vector<std::string>{"run", kPreset, "--robots", "4", "--mode", "dds", "--dds-discovery", "never"}}) {
    const CliResult r = run_cli(dir_, args);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.out, "");
  }
}

}  // namespace
}  // namespace ripsnav::test
