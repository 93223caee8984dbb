// What each output frame shows in time. By default one frame per selected trajectory step (the
// step's end configuration). `ripsnav render --fps F` instead samples the schedule: step k moves
// the team from trajectory step k-1 to step k during [T_{k-1}, T_k], T the cumulative duration_s
// of steps.csv, and frame j shows time T_S + j/F for every such time before T_E, then T_E itself
// (S..E the selected steps), so the last frame is always the final configuration. Positions come
// from the step's timed moves (paths.csv); robots without a move stand.
#pragma once
#include <cstddef>
#include <optional>
#include <vector>

#include "render/run_reader.hpp"

namespace ripsnav::render {

struct FrameTime {
  std::size_t frame = 0;  // run.frames index: the trajectory step shown, or the motion's start
  // Seconds into the schedule of step frames[frame].step + 1; none: the step's end configuration.
  std::optional<double> local_s;
  std::optional<double> clock_s;  // schedule time of the frame (sampled frames only)
};

// One untimed frame per trajectory step of run.frames.
std::vector<FrameTime> step_frames(const RunData& run);

// F frames per second of schedule time over run.frames (read with --every 1). Throws InputError
// ("--fps: ...") when fps is not a finite number > 0, when trajectory.csv skips steps
// (trajectory_every != 1) or when more than max_frames frames would result; nothing is allocated
// beyond max_frames + 1 entries.
std::vector<FrameTime> sample_schedule(const RunData& run, double fps, long long max_frames);

// The team at the frame's time: run.frames[at.frame] with the next step's moves applied at
// at.local_s (position_at, geometry/motion.hpp). A robot with several moves in the step follows
// the last one (in paths.csv order) that has started; before its first move it stands at its
// `from`. Failed flags are those of run.frames[at.frame].
RobotFrame positions_at(const RunData& run, const FrameTime& at);

}  // namespace ripsnav::render
