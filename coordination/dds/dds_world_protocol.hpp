// The world channel of the DDS mode (`ripsnav run --mode dds`): the messages between the world
// process (DdsPlanner, dds_planner.hpp) and the agent processes (dds_agent_host.hpp). It is a
// second DdsTransport in the partition "<team partition>.world" (so the team's protocol traffic
// never reaches the world process and the world's traffic never reaches the agents' handlers),
// over a team of robots + 1 ids: robots 0..n-1 are hosted by the agent processes, id n is the
// world. Range filter off (R = infinity): the world is not a robot.
//
// Every message has stage kWorldStage and its kind in ids[5] (as the Agent's own messages); the
// epoch field is the step. Per step:
//   world -> each robot   START   values[0..2] = its position, ids[0] = roster minimum
//   robot -> world        QUERY   a part of one sensing batch (LocalSensor::sense): ids[1] =
//                                 the batch's sequence, ids[4] = queries in the batch, ids[3] =
//                                 queries in this part (queries_per_part); query j of the part:
//                                 kind | if_prev << 4 in ids[0] (j = 0) or ids[2] (j = 1),
//                                 values[2Dj ..] a then b (a body query: b = a)
//   world -> robot        ANSWER  the batch's answers once its last part arrived: ids[1] = its
//                                 sequence, ids[2] = chunk, ids[3] = answers in the chunk (up to
//                                 kAnswersPerChunk); answer 32w + b of the chunk is bit b of
//                                 values[w] (an integer below 2^32, exact in a double)
//   robot -> world        COMMIT  values[0..2] from, values[3..5] to (Actuator::commit_move)
//   robot -> world        PUSH    (Actuator::start_push)
//   robot -> world        VIEWERS values[0..7] viewer ids, ids[0] = chunk, ids[1] = count
//   robot -> world        DECIDED ids[0] tail, ids[1] key.kind, ids[2..4] key.simplex,
//                                 values[0] key.key, [1..3] f, [4] examined, [5] sample,
//                                 [6] side, [7] viewers (sent after its VIEWERS chunks)
//   world -> all          GOAL    values[0..2] the new goal (a goal event; before the START of
//                                 the first step that uses it)
//   robot -> world        NBRS    up to kNbrsPerMessage neighbours (put_nbr, get_nbr): each as
//                                 id * 8 + its lists (bit 0 comm, 1 sensing, 2 motion), in
//                                 values[0..7], then ids[0..4], ids[6] (ids[7] = count); all
//                                 before the robot's first REPORT of the step
//   robot -> world        REPORT  ids[0] = owned fences, ids[1] = kReportDecide or kReportPath,
//                                 values[0..6] = messages sent per stage so far. Unasked: every
//                                 robot sends one once it has sent all its DECIDE part makes it
//                                 send, the push's robots one more after their last path message
//                                 (Actuator::sent_all); the world takes each robot's last counts
//   robot -> world        REFUSED the robot refused the step (Agent::poisoned: a late HELLO);
//                                 the step cannot decide, the world cancels it at once
// Once per process, before the first step:
//   robot -> world        READY   ids[0] = process index (sent by the process's first robot)
//                                 once its endpoints matched ours; the world's first START
//                                 waits until the world's writer matched that process's reader
//                                 too (DdsTransport::reaches: READY proves only the other way)
// At the end:
//   world -> all          QUIT
// One DDS writer per process delivers in order (reliable, keep-all), which the "sent after"
// notes rely on.
#pragma once
#include <cstdint>
#include <string>
#include <utility>

namespace ripsnav::ddsrun {

inline constexpr std::uint8_t kWorldStage = 0x40;

enum Kind : std::int32_t {
  kStart = 1,
  kQuery = 2,
  kAnswer = 3,
  kCommit = 4,
  kPush = 5,
  kViewers = 6,
  kDecided = 7,
  // 8 was END (the world asked for the reports; they now come unasked).
  kNbrs = 9,
  kReport = 10,
  kReady = 11,
  kQuit = 12,
  kRefused = 13,
  kGoal = 14,
};

// NBRS entries: 8 in values, 6 in ids (ids[5] is the kind, ids[7] the count).
inline constexpr int kNbrsPerMessage = 14;
inline int nbr_id_slot(int i) { return i < 5 ? i : 6; }  // entry 8 + i
template <class M>
void put_nbr(M& m, int i, int id, int lists) {
  const std::int64_t e = std::int64_t{id} * 8 + lists;
  if (i < 8) m.values[static_cast<std::size_t>(i)] = static_cast<double>(e);
  else m.ids[static_cast<std::size_t>(nbr_id_slot(i - 8))] = static_cast<std::int32_t>(e);
}
template <class M>
void put_nbr_count(M& m, int count) { m.ids[7] = count; }
template <class M>
int nbr_count(const M& m) { return m.ids[7]; }
// (id, lists) of entry i.
template <class M>
std::pair<int, int> get_nbr(const M& m, int i) {
  const std::int64_t e = i < 8 ? static_cast<std::int64_t>(m.values[static_cast<std::size_t>(i)])
                               : std::int64_t{m.ids[static_cast<std::size_t>(nbr_id_slot(i - 8))]};
  return {static_cast<int>(e / 8), static_cast<int>(e % 8)};
}

enum ReportPart : std::int32_t { kReportDecide = 0, kReportPath = 1 };

enum QueryKind : std::int32_t { kBodyFits = 0, kSweptClear = 1, kSightClear = 2 };
inline constexpr std::int32_t kIfPrev = 16;  // QUERY: asked only when the previous one held
inline constexpr int kAnswersPerChunk = 256;
// Two D-dimensional points per query, in the 8 values of a part: 2D 2, 3D 1.
inline constexpr int queries_per_part(int dim) { return 8 / (2 * dim); }

inline std::string world_partition(const std::string& team_partition) {
  return team_partition + ".world";
}

// Participants per host for k agent processes: two per agent process, one for the world, one
// spare (the port range is derived from it, so every process must use the same value).
inline int participants_for(int processes) { return 2 * processes + 2; }

}  // namespace ripsnav::ddsrun
