// The mission runner: each step runs sense -> plan -> execute -> certify, and reports to a sink
// (the run folder in production, memory in tests).
//
// Final status rules (documented for users in README):
//  * every robot lies inside the goal ball (stop_when_gathered, the default)  -> reached
//  * the planner reached a fixed point (no candidate of any kind yields a tail) and
//      - the mean robot-goal distance is <= goal_radius            -> reached
//      - otherwise, some robot lies within goal_radius              -> rendezvous
//      - otherwise                                                   -> stalled
//  * the team's mean heuristic distance has not improved by eta over stall_window steps -> stalled
//  * max_steps steps ran                                           -> max_steps
//  * the certificate found a violation                             -> violation
//  * an interrupt flag was raised (SIGINT)                         -> interrupted
#pragma once
#include <atomic>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "coordination/defs.hpp"
#include "coordination/environment.hpp"
#include "coordination/heuristic.hpp"
#include "coordination/planner.hpp"

namespace ripsnav {

enum class MissionStatus : std::uint8_t {
  Reached,
  Rendezvous,
  Stalled,
  MaxSteps,
  Violation,
  Partitioned,
  Interrupted,
};
const char* to_string(MissionStatus s);

template <int D>
struct MissionDef {
  PlannerDef planner;
  RobotDef robot;
  Vec<D> goal = Vec<D>::Zero();
  double goal_radius = 30.0;  // resolved (auto is resolved by goal_radius_auto)
  int max_steps = 5000;
  bool certify = true;
  // End `reached` as soon as the whole team is inside the goal ball (the thesis's "steps to the
  // goal"); false runs on until the planner's fixed point (the team packs around the goal).
  bool stop_when_gathered = true;
  int stall_window = 0;       // 0 = auto: max(200, 4 N)
};

// Radius of a disc (ball in 3D) holding n robots at lattice spacing s = R - delta, times slack:
// 2D: sqrt(n * (sqrt(3)/2) s^2 / pi) * slack; 3D: cbrt(n * s^3 / sqrt(2) * 3 / (4 pi)) * slack.
double goal_radius_auto(int dim, int n, double spacing, double slack = 1.5);

struct StepStats {
  int step = 0;
  double compute_ms = 0.0;   // planning only
  double certify_ms = 0.0;
  double duration_s = 0.0;   // time of the sequential push at max_speed
  double min_separation = 0.0;  // after the step
  double min_clearance = 0.0;   // after the step
};

struct MissionSummary {
  MissionStatus status = MissionStatus::MaxSteps;
  int steps = 0;
  int robots = 0;
  double final_mean_distance = 0.0;
  double final_max_distance = 0.0;
  double makespan_s = 0.0;
  double compute_ms_total = 0.0;
  double certify_ms_total = 0.0;
  int violations = 0;
  double min_separation = 0.0;  // over the whole mission
  double min_clearance = 0.0;
};

// A certificate check of one step: returns a description of the first violation, if any.
template <int D>
struct CertifyResult {
  bool ok = true;
  std::string kind;
  std::vector<int> robots;
  std::string detail;
};
template <int D>
using CertifyFn = std::function<CertifyResult<D>(int step, std::span<const Vec<D>> before,
                                                 std::span<const Move<D>> moves,
                                                 std::span<const Vec<D>> after)>;

template <int D>
class MissionSink {
 public:
  virtual ~MissionSink() = default;
  virtual void begin(std::span<const Vec<D>> pos) = 0;
  virtual void step(const StepPlan<D>& plan, const StepStats& st, std::span<const Vec<D>> pos) = 0;
  virtual void event(const std::string& json_object) = 0;
  virtual void violation(int step, const CertifyResult<D>& v, std::span<const Vec<D>> before,
                         std::span<const Vec<D>> after) = 0;
  virtual void finish(const MissionSummary& s) = 0;
};

template <int D>
MissionSummary run_mission(const MissionDef<D>& def, Environment<D>& env, const GoalHeuristic<D>& h,
                           std::vector<Vec<D>> pos, const CertifyFn<D>& certify,
                           MissionSink<D>& sink, const std::atomic<bool>* interrupt = nullptr);

// Minimum pairwise centre distance (neighbours within R only; R if none) and minimum obstacle /
// bounds clearance of the bodies' centres, for reporting.
template <int D>
double min_separation(std::span<const Vec<D>> pos, double R);

}  // namespace ripsnav
