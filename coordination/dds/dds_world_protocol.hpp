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
//   world -> all          END     the step is over: report
//   world -> all          GOAL    values[0..2] the new goal (a goal event; before the START of
//                                 the first step that uses it)
//   robot -> world        NBRS    ids[0] = list (0 comm, 1 sensing, 2 motion), ids[1] = count,
//                                 values[0..7] neighbour ids
//   robot -> world        REPORT  ids[0] = owned fences, values[0..6] = messages sent per stage
//                                 (sent after its NBRS messages)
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
  kEnd = 8,
  kNbrs = 9,
  kReport = 10,
  kReady = 11,
  kQuit = 12,
  kRefused = 13,
  kGoal = 14,
};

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
