// The agents' messages (private to coordination/decentralized/agent*.cpp): their types, what each
// carries, and the packings shared by senders and receivers.
//
// Every message carries the epoch, its stage and its type in ids[5]; ids[6], ids[7] belong to the
// link layer. The rest, per type:
//   HELLO    (broadcast)       values[0..D-1] my position, values[3] my heuristic value.
//   FLAGS    (to neighbours)   my halves of the edge facts, 16 neighbours per chunk: ids[1] chunk,
//                              ids[2] chunks, ids[3] entries; values[k] two ids (even entry times
//                              2^26 plus odd entry); 3 bits per entry in ids[0] (entries 0-7) and
//                              ids[4] (8-15).
//   VISITED  (to sensing)      ids[0] my DFS discovery number.
//   TOKEN    (to one)          ids[0] the receiver's discovery number, ids[1] mine.
//   BOUNCE   (to the sender)   ids[0] my discovery number (already visited).
//   RETURN   (to DFS parent)   ids[0] the counter, ids[1] my low, values[0..3] my subtree's sums
//                              (robots, motion edges, push edges, fences).
//   DOWN     (to DFS children) a round: ids[4] its number, ids[3] its kind (Rk, packed with the
//                              candidate for QUERY/CHECK), then per kind
//                              QUERY/FLOOD ids[0] kind index, ids[1] has a last key, ids[2] exact
//                                    (fetch the flood's winner), values[0..6] the key (put_key);
//                              CHECK the candidate (key, node, vertices) in ceil(len/8) parts:
//                                    ids[0..2] simplex, ids[3] pack(), values the part's doubles;
//                              BFS   ids[0] graph, ids[1] viewer mask, ids[2] head block | anchors<<4;
//                              TREE  ids[0] graph, ids[1] bridge pass;
//                              CAP   ids[0] graph, ids[1] depth, ids[2] id, values[0] h of the best
//                                    leaf, values[1] bridge pass;
//                              DECIDE ids[0] 1 = a tail (ids[1] tail, ids[2] graph), 0 = fixed point;
//                              WAVE, LABEL, COUNT nothing.
//   UP       (to DFS parent)   a round's subtree result: ids[4] round, ids[3] kind, then
//                              QUERY the subtree's least candidate (parts as CHECK's DOWN);
//                              CHECK ids[0] witness bits (OR), ids[1..3] slot labels (max);
//                              BFS/WAVE ids[0] capable, ids[1] pending sends, values[1] DEPTH
//                                    sent, values[2] DEPTH received;
//                              TREE  ids[0] best leaf's depth (0 none), ids[1] its id, values[0]
//                                    its h, ids[2] leaves examined;
//                              CAP   ids[0] leaves before the cap key; COUNT ids[0] components.
//   DEPTH    (to graph nbrs)   ids[0] my motion depth (or label), ids[1] my push depth, ids[3]
//                              graph (motion or labels), ids[4] the CHECK's round.
//   DSACK    (to one)          label flood acknowledgment: ids[0] capable, ids[3] graph, ids[4] round.
//   PARENT   (one level up)    ids[0] my parent, ids[1] my depth, ids[3] graph, ids[4] round.
//   PATHOK   (to children)     ids[0] the path is clear down to me, ids[3] graph, ids[4] round.
//   PREPARE, COMMIT, READY     ids[0] graph.
//   CONS     (to sensing)      ids[0] has a key, ids[3] FLOOD, ids[4] round, values[0..6] the key.
//   CONSACK  (to one)          ids[4] round.
#pragma once
#include <climits>
#include <cstdint>

#include "coordination/mission/transport.hpp"
#include "topology/order.hpp"

namespace ripsnav::agent_detail {

// Message type in ids[5].
enum Mt : std::int32_t {
  kHello = 1,
  kFlags,
  kVisited,
  kToken,
  kBounce,
  kReturn,
  kDown,
  kUp,
  kDepth,
  kDsAck,
  kParent,
  kPathOk,
  kPrepare,
  kCommit,
  kReady,
  kCons,     // flooding consensus (Consensus::Flood): a robot's best candidate key
  kConsAck,  // its Dijkstra-Scholten acknowledgment
};
// Rounds on the aggregation tree.
enum Rk : int { kQuery = 1, kCheck, kBfs, kTreeRound, kCap, kDecide, kLabel, kCount, kWave, kFlood };
// Waves of the hop-tree flood's termination detection before the root gives the step up.
constexpr int kMaxWaves = 256;
constexpr int kMotion = 0, kPush = 1;  // the two hop-tree graphs
constexpr int kLabels = 2;             // the motion-component flood (its value is a label)
constexpr std::uint8_t kLos = 1, kClear = 2, kPushOk = 4;
constexpr int kInf = INT_MAX;
constexpr int kFlagsPerChunk = 16;
constexpr double kIdShift = 67108864.0;  // 2^26: two robot ids per FLAGS double
// CHECK witness bits.
constexpr int kObstacle = 1, kOverlap = 2, kCuts = 4;
constexpr int kViewerShift = 3, kHeadShift = 6, kAnchorShift = 9;

// Packs round kind, part, candidate kind/side/sample and "has" into ids[3].
inline std::int32_t pack(int rk, int part, const CandidateKey& k, bool has) {
  return rk | (part << 4) | (int(k.kind) << 6) | ((int(k.side) + 1) << 8) | (int(has) << 10) |
         (k.sample << 11);
}
inline int rk_of(std::int32_t v) { return v & 15; }
inline int part_of(std::int32_t v) { return (v >> 4) & 3; }
inline bool has_of(std::int32_t v) { return ((v >> 10) & 1) != 0; }
inline void unpack_key(std::int32_t v, CandidateKey& k) {
  k.kind = static_cast<std::int8_t>((v >> 6) & 3);
  k.side = static_cast<std::int8_t>(((v >> 8) & 3) - 1);
  k.sample = v >> 11;
}

// A whole candidate key in values[0..6] (QUERY's last key, CONS).
inline void put_key(Message& m, const CandidateKey& k) {
  m.values[0] = k.key;
  m.values[1] = k.kind;
  m.values[2] = k.side;
  m.values[3] = k.sample;
  for (int s = 0; s < 3; ++s) m.values[static_cast<std::size_t>(4 + s)] = k.simplex[static_cast<std::size_t>(s)];
}
inline CandidateKey get_key(const Message& m) {
  CandidateKey k;
  k.key = m.values[0];
  k.kind = static_cast<std::int8_t>(m.values[1]);
  k.side = static_cast<std::int8_t>(m.values[2]);
  k.sample = static_cast<int>(m.values[3]);
  for (int s = 0; s < 3; ++s) k.simplex[static_cast<std::size_t>(s)] = static_cast<int>(m.values[static_cast<std::size_t>(4 + s)]);
  return k;
}

// Leaf order of the tail search: deeper first, then farther from the goal, then lower id.
// The bridge pass (planner.cpp) orders by the heuristic first: farther from the goal, deeper, id.
struct LeafKey {
  int depth = 0;
  double h = 0;
  int id = -1;
  bool bridge = false;
  bool before(const LeafKey& o) const {
    if (bridge) {
      if (h != o.h) return h > o.h;
      if (depth != o.depth) return depth > o.depth;
      return id < o.id;
    }
    if (depth != o.depth) return depth > o.depth;
    if (h != o.h) return h > o.h;
    return id < o.id;
  }
};

}  // namespace ripsnav::agent_detail
