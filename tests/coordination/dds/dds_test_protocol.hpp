// The scripted conversation between dds_transport_test.cpp (process A: robots 0 and 1) and the
// dds_transport_peer helper (process B: robots 2 and 3). A drives; B only reacts:
//   kPing      to r      -> r echoes the message back to the sender as kPong
//   kBcast     broadcast -> every robot of B that receives it answers kBcastAck, ids[0] = itself
//   kBulk      to r      -> r checks ids[0] == its count so far (reliable, in order), counts it
//   kBulkEnd   to r      -> r answers kBulkReport: ids[0] = count, ids[1] = out-of-order samples
//   kMove      to 2      -> B publishes the pose (values[0..2]) of robot ids[0], answers kMoved
//   kBulkBack  to 2      -> robot 2 sends ids[0] kBulk (ids[0] = 0, 1, ...) then kBulkEnd back
//   kQuit      to 2      -> B flushes, prints its summary line and exits 0
// Summary line on B's stdout: "peer r2=N r3=N out_of_range=N unknown_position=N".
#pragma once
#include <cstdint>

#include "geometry/types.hpp"

namespace ripsnav::ddstest {

enum Stage : std::uint8_t {
  kPing = 1,
  kPong,
  kBcast,
  kBcastAck,
  kBulk,
  kBulkEnd,
  kBulkReport,
  kMove,
  kMoved,
  kBulkBack,
  kQuit,
};

constexpr int kRobots = 4;
constexpr double kR = 10.0;
// Start poses: 0 and 2 are neighbours; 1 and 3 are far from everyone.
inline Vec3 start_pose(int robot) {
  constexpr double x[kRobots] = {0.0, 100.0, 5.0, 200.0};
  return Vec3(x[robot], 0.0, 0.0);
}

}  // namespace ripsnav::ddstest
