// Process B of the DDS multi-process test (see dds_test_protocol.hpp): robots 2 and 3.
//   dds_transport_peer DOMAIN PARTITION
// Exit codes: 0 done, 2 usage, 3 process A never appeared, 4 no kQuit within the deadline,
// 5 an exception (its text on stderr).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "coordination/dds/dds_transport.hpp"
#include "tests/coordination/dds_test_protocol.hpp"

using namespace ripsnav;
using namespace ripsnav::ddstest;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: dds_transport_peer DOMAIN PARTITION\n");
    return 2;
  }
  try {
    DdsDef def;
    def.domain_id = std::atoi(argv[1]);
    def.partition = argv[2];
    def.robots = kRobots;
    def.local_robots = {2, 3};
    def.R = kR;
    DdsTransport t(def);
    for (int r : def.local_robots) t.publish_state(r, start_pose(r));
    if (t.wait_for_transports(2, 10000) != WaitStatus::Ready) return 3;

    bool quit = false;
    std::uint64_t got[kRobots] = {}, bulk[kRobots] = {}, disorder[kRobots] = {};
    for (int r : def.local_robots) {
      t.on_receive(r, [&, r](const Message& m) {
        ++got[r];
        Message a = m;
        switch (m.stage) {
          case kPing:
            a.stage = kPong;
            t.send(r, m.sender, a);
            break;
          case kBcast:
            a.stage = kBcastAck;
            a.ids[0] = r;
            t.send(r, m.sender, a);
            break;
          case kBulk:
            if (m.ids[0] != static_cast<std::int32_t>(bulk[r])) ++disorder[r];
            ++bulk[r];
            break;
          case kBulkEnd:
            a.stage = kBulkReport;
            a.ids[0] = static_cast<std::int32_t>(bulk[r]);
            a.ids[1] = static_cast<std::int32_t>(disorder[r]);
            t.send(r, m.sender, a);
            break;
          case kMove:
            t.publish_state(m.ids[0], Vec3(m.values[0], m.values[1], m.values[2]));
            a.stage = kMoved;
            t.send(r, m.sender, a);
            break;
          case kBulkBack: {
            Message b;
            b.stage = kBulk;
            for (std::int32_t i = 0; i < m.ids[0]; ++i) {
              b.ids[0] = i;
              t.send(r, m.sender, b);
            }
            b.stage = kBulkEnd;
            b.ids[0] = m.ids[0];
            t.send(r, m.sender, b);
            break;
          }
          case kQuit:
            quit = true;
            break;
          default:
            break;
        }
      });
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(25);
    while (!quit) {
      if (std::chrono::steady_clock::now() > deadline) return 4;
      t.poll(50);
    }
    t.flush(5000);
    const DdsCounters& c = t.counters();
    std::printf("peer r2=%llu r3=%llu out_of_range=%llu unknown_position=%llu\n",
                static_cast<unsigned long long>(got[2]), static_cast<unsigned long long>(got[3]),
                static_cast<unsigned long long>(c.out_of_range),
                static_cast<unsigned long long>(c.unknown_position));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_transport_peer: %s\n", e.what());
    return 5;
  }
}
