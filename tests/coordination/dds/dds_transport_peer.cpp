// Process B of the DDS multi-process test (see dds_test_protocol.hpp): robots 2 and 3.
//   dds_transport_peer DOMAIN PARTITION
// Exit codes: 0 done, 2 usage, 3 process A never appeared, 4 no kQuit within the deadline,
// 5 an exception (its text on stderr).
//   dds_transport_peer DOMAIN PARTITION --foreign-type
// Instead, a program with another IDL: a bare Cyclone participant (built-in loopback config)
// with a writer and a reader on "rt/ripsnav/msg" in PARTITION, but of the type RobotState. It
// prints "seen" once it has discovered a writer of ripsnav::dds::Msg on that topic (in any
// partition), then idles until killed (exit 6 after 25 s; 7 when a Cyclone call fails).
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <thread>

#include "coordination/dds/dds_transport.hpp"
#include "tests/coordination/dds/dds_test_protocol.hpp"

// The transport's generated descriptor (ripsnav_msgs.idl, compiled into ripsnav::dds): the
// foreign program publishes this type under the message topic's name.
extern "C" const dds_topic_descriptor_t ripsnav_dds_RobotState_desc;

using namespace ripsnav;
using namespace ripsnav::ddstest;

namespace {

int foreign_type(int domain, const char* partition) {
  auto ok = [](dds_return_t rc, const char* what) {
    if (rc < 0) {
      std::fprintf(stderr, "dds_transport_peer: %s: %s\n", what, dds_strretcode(rc));
      std::exit(7);
    }
    return rc;
  };
  const std::string config = dds_loopback_config(8);
  ok(dds_create_domain(domain, config.c_str()), "dds_create_domain");
  const dds_entity_t p = ok(dds_create_participant(domain, nullptr, nullptr), "participant");
  dds_qos_t* q = dds_create_qos();
  dds_qset_partition1(q, partition);
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  const dds_entity_t pub = ok(dds_create_publisher(p, q, nullptr), "publisher");
  const dds_entity_t sub = ok(dds_create_subscriber(p, q, nullptr), "subscriber");
  const dds_entity_t t =
      ok(dds_create_topic(p, &ripsnav_dds_RobotState_desc, "rt/ripsnav/msg", q, nullptr), "topic");
  ok(dds_create_writer(pub, t, q, nullptr), "writer");
  ok(dds_create_reader(sub, t, q, nullptr), "reader");
  dds_delete_qos(q);
  const dds_entity_t pubs =
      ok(dds_create_reader(p, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr), "builtin");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(25);
  bool seen = false;
  while (std::chrono::steady_clock::now() < deadline) {
    if (!seen) {
      void* samples[64] = {};
      dds_sample_info_t info[64];
      const dds_return_t n = ok(dds_read(pubs, samples, info, 64, 64), "dds_read");
      for (dds_return_t i = 0; i < n; ++i) {
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        seen = seen || (info[i].valid_data && std::strcmp(e->topic_name, "rt/ripsnav/msg") == 0 &&
                        std::strcmp(e->type_name, "ripsnav::dds::Msg") == 0);
      }
      if (n > 0) dds_return_loan(pubs, samples, n);
      if (seen) {
        std::printf("seen\n");
        std::fflush(stdout);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return 6;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::strcmp(argv[3], "--foreign-type") == 0)
    return foreign_type(std::atoi(argv[1]), argv[2]);
  if (argc != 3) {
    std::fprintf(stderr, "usage: dds_transport_peer DOMAIN PARTITION [--foreign-type]\n");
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
