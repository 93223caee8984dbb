// The run folder sink: streams trajectory.csv, steps.csv, paths.csv and events.jsonl while the
// mission runs, and writes summary.json atomically (write, then rename) at the end, so an
// interrupted run still leaves a valid folder. world.json and scenario.resolved.yaml are written
// by the caller, which owns the world and the scenario.
//
// steps.csv: step,frontier_kind,frontier_x,frontier_y[,frontier_z],tail,path_length,moved,
//   pushes,duration_s,compute_ms,certify_ms,comm_components,sensing_components,min_separation,
//   min_clearance,fence,viewers,path
//   Row k is planned on the positions after step k-1; its frontier, tail, fence, viewers and path
//   describe push 0 (pushes.csv has every push); moved counts every push's moves, duration_s is
//   the schedule's length (the largest t_end). fence, viewers and path are robot ids joined by
//   ';' (path runs tail -> head), which the renderer uses to colour roles. A step in which events
//   changed the team and nothing moved (the mission then ended) has frontier_kind `none`, empty
//   frontier coordinates, tail -1 and 0 pushes.
// pushes.csv: step,push,frontier_kind,frontier_x,frontier_y[,frontier_z],tail,path_length,fence,
//   viewers,path: one row per push of every step that moved, push 0, 1, ... in sequential order.
// events.jsonl: one JSON object per line, "event" first: start, fail, insert, insert_refused,
//   goal, partitioned, no_active_robots, corridor_entered / corridor_left, bridge, gathered,
//   fixed_point, oscillation, violation, termination.
#pragma once
#include <cstdio>
#include <memory>
#include <string>

#include "coordination/mission/mission.hpp"
#include "coordination/mission/run_io.hpp"

namespace ripsnav {

struct RunMeta {
  std::string scenario;   // scenario name
  std::string version;    // ripsnav version (git describe)
  std::uint64_t seed = 0;
  std::uint64_t map_seed = 0;
  double R = 0, r = 0, delta = 0, goal_radius = 0;
  double max_speed = 1;
  std::vector<double> goal;  // at the start (summary.json has the final one)
  std::string heuristic;
  std::string mode = "centralized";
  std::string network;  // decentralized: e.g. "latency uniform:0.1:1 loss 0 dup 0"
  // trajectory.csv holds step 0, every k-th step and the last one (k = 0: only the first and the
  // last): at 10k robots one step is 0.5 MB, a whole mission tens of GB.
  int trajectory_every = 1;
};

template <int D>
class RunFolderSink final : public MissionSink<D> {
 public:
  RunFolderSink(const std::string& dir, RunMeta meta);
  ~RunFolderSink() override;
  void begin(std::span<const Vec<D>> pos, std::span<const RobotState> state) override;
  void step(const StepPlan<D>& plan, const StepStats& st, std::span<const Vec<D>> pos,
            std::span<const RobotState> state) override;
  void event(const std::string& json_object) override;
  void violation(int step, const CertifyResult<D>& v, std::span<const Vec<D>> before,
                 std::span<const Vec<D>> after) override;
  void finish(const MissionSummary& s) override;

 private:
  std::string dir_;
  RunMeta meta_;
  std::unique_ptr<TrajectoryWriter<D>> traj_;
  std::unique_ptr<PathsWriter<D>> paths_;
  std::FILE* steps_ = nullptr;
  std::FILE* pushes_ = nullptr;
  std::FILE* events_ = nullptr;
  // With trajectory_every != 1: the newest step, written at finish() unless it already was.
  std::vector<Vec<D>> last_pos_;
  std::vector<RobotState> last_state_;
  int last_step_ = 0, written_step_ = 0;
  bool decentralized() const { return meta_.mode != "centralized"; }
};

// The text of summary.json for a mission's metadata and summary (what RunFolderSink::finish
// writes; the bindings' Summary reads it without a run folder).
std::string summary_json(const RunMeta& meta, const MissionSummary& s, int dim);

// Formats a double so that it reads back bit-identical (%.17g).
std::string fmt_double(double v);
// Round-trip text of a finite double that always looks like floating point (JSON output):
// 10.0 -> "10.0", 0.1 -> "0.10000000000000001".
std::string format_double(double v);
// "(x, y[, z])" with fmt_double coordinates (warnings, explain).
template <int D>
std::string text_point(const Vec<D>& p) {
  std::string s = "(";
  for (int d = 0; d < D; ++d) s += (d ? ", " : "") + fmt_double(p[d]);
  return s + ")";
}

}  // namespace ripsnav
