// DdsPlanner (the world side of the DDS mode) against a scripted agent in a thread of this
// process: the world must not write a step's START before its writer has matched the agent's
// reader. READY proves only the other direction, and a START written before the match is lost
// (volatile topic): the step then hangs until its timeout and is cancelled.
//
// Its own DDS domain (52: the CLI tests use 41 .. 51, dds_transport_tests 60 and up) and a
// partition named after the pid, so concurrent runs cannot hear each other.
#include "coordination/dds/dds_planner.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "coordination/dds/dds_transport.hpp"
#include "coordination/dds/dds_world_protocol.hpp"
#include "tests/coordination/test_env.hpp"

namespace ripsnav {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kDomain = 52;

Message world_msg(ddsrun::Kind k, std::uint64_t epoch) {
  Message m;
  m.stage = ddsrun::kWorldStage;
  m.epoch = epoch;
  m.ids[5] = k;
  return m;
}

// The one agent process of a one-robot team (robot 0; the world is robot 1). It says READY as
// soon as its writer matched the world's reader, but opens its reader only `late_ms` later (as
// discovery under load may match it late). Every START gets a fixed point (DECIDED, tail -1),
// and a REPORT; QUIT ends it. `starts` counts the STARTs it received.
void scripted_agent(const std::string& partition, double late_ms, std::atomic<int>& starts,
                    std::atomic<bool>& quit) {
  DdsDef d;
  d.domain_id = kDomain;
  d.partition = ddsrun::world_partition(partition);
  d.local_robots = {0};
  d.robots = 2;
  d.max_participants = ddsrun::participants_for(1);
  d.open_reader = false;
  DdsTransport t(d);
  std::uint64_t epoch = 0;
  t.on_receive(0, [&](const Message& m) {
    if (m.ids[5] == ddsrun::kStart && m.epoch > epoch) {
      epoch = m.epoch;
      ++starts;
      Message dec = world_msg(ddsrun::kDecided, epoch);
      dec.ids[0] = -1;  // no tail: a fixed point, no VIEWERS
      t.send(0, 1, dec);
      Message rep = world_msg(ddsrun::kReport, epoch);  // unasked, as the agents' sent_all
      rep.ids[1] = ddsrun::kReportDecide;
      t.send(0, 1, rep);
    } else if (m.ids[5] == ddsrun::kQuit) {
      quit = true;
    }
  });
  // 1: with no reader of its own, only the world's reader counts for its writer.
  if (t.wait_for_transports(1, 20000) != WaitStatus::Ready) return;
  Message ready = world_msg(ddsrun::kReady, 0);
  ready.ids[0] = 0;
  t.send(0, 1, ready);
  std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(late_ms));
  t.open_reader();
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (!quit && Clock::now() < deadline) t.poll(5);
}

TEST(DdsPlanner, StartWaitsUntilTheAgentsReaderIsMatched) {
  const std::string partition = "ripsnav-planner-test-" + std::to_string(::getpid());
  std::atomic<int> starts{0};
  std::atomic<bool> quit{false};
  std::thread agent(scripted_agent, partition, 500.0, std::ref(starts), std::ref(quit));
  {
    test::FreeBox<2> env(50, 1);
    DdsRunDef def;
    def.domain_id = kDomain;
    def.partition = partition;
    def.processes = 1;
    def.start_timeout_ms = 20000;
    def.step_timeout_ms = 5000;  // a lost START: Cancelled after this
    DdsPlanner<2> planner(PlannerDef{}, RobotDef{}, env, def);
    const std::vector<Vec2> pos = {Vec2(0, 0)};
    for (int step = 1; step <= 2; ++step) {
      const StepPlan<2> plan = planner.plan(pos);
      EXPECT_EQ(plan.status, PlanStatus::FixedPoint) << "step " << step << ": " << planner.cancel_reason();
      EXPECT_EQ(starts.load(), step);
    }
  }  // QUIT
  agent.join();
  EXPECT_TRUE(quit.load());
}

}  // namespace
}  // namespace ripsnav
