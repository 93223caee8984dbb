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
//   VISITED  (to sensing)      ids[0] my DFS discovery number (only a root that has nobody to
//                              try; everybody else's first TOKEN or RETURN carries the news).
//   TOKEN    (to one, or to sensing as my first after my visit) ids[0] the receiver's discovery
//                              number, ids[1] mine, ids[2] the receiver, ids[3] mine again.
//   BOUNCE   (to the sender)   ids[0] my discovery number (already visited).
//   RETURN   (to DFS parent, or to sensing as my first after my visit) ids[0] the counter, ids[1]
//                              my low, ids[2] the parent, ids[3] my discovery number,
//                              values[0..3] my subtree's sums (robots, motion edges, push edges,
//                              fences), values[4] its largest h of a robot that is not a cut
//                              vertex.
//   DOWN     (to DFS children, one multicast) a round: ids[4] its number, ids[3] its kind (Rk,
//                              and for CHECK the part << 4), then per kind
//                              QUERY/FLOOD ids[0] kind index, ids[1] has a last key, ids[2] exact
//                                    (fetch the flood's winner) | batch size k << 1, values[0..6]
//                                    the key (put_key);
//                              CHECK the batch: the next k candidates in the total order, as a
//                                    candidate list (below);
//                              BFS   ids[0] graph, ids[1] viewer mask, ids[2] head block |
//                                    anchors << 4 | the candidate's index in the batch << 8;
//                              TREE  ids[0] graph, ids[1] bridge pass;
//                              CAP   ids[0] graph, ids[1] depth, ids[2] id, values[0] h of the best
//                                    leaf, values[1] bridge pass;
//                              DECIDE ids[0] 1 = a tail (ids[1] tail, ids[2] graph), 0 = fixed point;
//                              WAVE, LABEL, COUNT nothing.
//                              QUERY, FLOOD, BFS and LABEL may carry the root's notice that the
//                              last hop-depth flood found no capable robot: ids[2] bit
//                              kNoticeBit, its key in values[notice_slot(kind)].
//   UP       (to DFS parent)   a round's subtree result: ids[4] round, ids[3] kind, then
//                              QUERY the subtree's k least candidates (a candidate list);
//                              CHECK per candidate of the batch its witness bits (OR), four per
//                                    double in values (13 bits each), ids[0..2] slot labels (max;
//                                    the bridge pass, one candidate per batch);
//                              BFS/WAVE ids[0] capable, ids[1] pending sends, values[1] DEPTH
//                                    sent, values[2] DEPTH received;
//                              TREE  ids[0] best leaf's depth (0 none), ids[1] its id, values[0]
//                                    its h, ids[2] leaves examined;
//                              CAP   ids[0] leaves before the cap key; COUNT ids[0] components.
//   Candidate list (QUERY's UP, CHECK's DOWN): the candidates' doubles in one stream, 8 per part:
//                              ids[3] kind | part << 4, ids[0] parts, ids[1] candidates; per
//                              candidate (put_cand) kind + 4 (side + 1) + 16 nv + 64 sample +
//                              2^22 simplex[0], the other simplex ids two per double, the key, the
//                              node (degenerate only: a fence's follows from its vertices), the
//                              vertices.
//   DEPTH    (to graph nbrs)   ids[0] my motion depth (or label), ids[1] my push depth, ids[3]
//                              graph (motion or labels), ids[4] the candidate's serial (its
//                              CHECK's round and its index in the batch).
//   DSACK    (to one)          label flood acknowledgment: ids[0] capable, ids[3] graph, ids[4] serial.
//   PARENT   (one level up)    ids[0] my parent, ids[1] my depth, ids[3] graph, ids[4] serial.
//   PATHOK   (to children)     ids[0] the path is clear down to me, ids[3] graph, ids[4] serial.
//   PREPARE, COMMIT, READY     ids[0] graph.
//   CONS     (to sensing)      ids[0] has a key, ids[3] FLOOD, ids[4] round, values[0..6] the key.
//   CONSACK  (to one)          ids[4] round.
//   JOIN     (to sensing)      ids[0] my echo parent (-1 at the root); its receiver ignores it.
//   ECHO     (to echo parent)  the sender is a child of the receiver's; values[0..2] its subtree's
//                              robots, motion edges, push edges, values[3] the largest h of a
//                              robot that knows alone it is no cut vertex, ids[0] how many robots
//                              could not tell (AgentDef::token_when_needed).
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
  kJoin,     // echo flood (AgentDef::echo_tree): ids[0] the sender's parent (-1: the root)
  kEcho,     // to the echo parent once every sensing neighbour was heard: I am your child
};
// Rounds on the aggregation tree.
enum Rk : int { kQuery = 1, kCheck, kBfs, kTreeRound, kCap, kDecide, kLabel, kCount, kWave, kFlood };
// The incapable-flood notice (above): which DOWNs carry it, and where its key goes.
constexpr std::int32_t kNoticeBit = 1 << 20;
inline bool carries_notice(int rk) { return rk == kQuery || rk == kFlood || rk == kBfs || rk == kLabel; }
inline std::size_t notice_slot(int rk) { return rk == kQuery || rk == kFlood ? 7 : 0; }
// Waves of the hop-tree flood's termination detection before the root gives the step up.
constexpr int kMaxWaves = 256;
constexpr int kMotion = 0, kPush = 1;  // the two hop-tree graphs
constexpr int kLabels = 2;             // the motion-component flood (its value is a label)
constexpr std::uint8_t kLos = 1, kClear = 2, kPushOk = 4;
constexpr int kInf = INT_MAX;
constexpr int kFlagsPerChunk = 16;
constexpr double kIdShift = 67108864.0;  // 2^26: two robot ids per FLAGS double
constexpr double kMetaShift = 4194304.0;  // 2^22: a candidate's kind/side/nv/sample below it, an id above
// CHECK witness bits.
constexpr int kObstacle = 1, kOverlap = 2, kCuts = 4;
constexpr int kViewerShift = 3, kHeadShift = 6, kAnchorShift = 9;
// Some viewer does not know its motion component incapable at the candidate's key (no notice of
// a failed flood at a key no greater reached it): without it the root floods nothing.
constexpr int kMaybeCapable = 1 << 12;

// A CHECK carries at most kMaxBatch candidates (four witness sets per double of its UP).
constexpr int kMaxBatch = 32;
constexpr int kWitnessBits = 13;  // four per double: below 2^52, exact
// A tail-stage serial is round * kSerialStride + 1 + the candidate's index (the CHECK itself: + 0).
constexpr int kSerialStride = kMaxBatch + 1;

inline int rk_of(std::int32_t v) { return v & 15; }
inline int part_of(std::int32_t v) { return v >> 4; }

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
