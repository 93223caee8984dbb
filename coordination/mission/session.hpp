// The mission API: from a Scenario (with the caller's overrides applied) and the run options that
// are not scenario keys, build everything a mission needs (world, heuristic, placement, the
// planner of the mode, certificate, events, run folder) and run it step by step or to the end.
// `ripsnav run`, the DDS world process, the benches and the Python bindings all run missions
// through it. Plain values in and out: positions as contiguous doubles, errors as InputError.
//
// The session is planner-free (ripsnav::mission): the planner comes from a PlannerSource, so that
// the DDS world links no Planner. coordination/modes/local_planners.hpp gives the in-process ones
// (centralized, decentralized) and open_session() there builds a session for a scenario's mode.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "coordination/mission/defs.hpp"
#include "coordination/mission/environment.hpp"
#include "coordination/mission/mission.hpp"
#include "coordination/mission/step_plan.hpp"
#include "maps/scenario.hpp"

namespace ripsnav {

template <int D>
using PlannerFactory =
    std::function<std::unique_ptr<StepPlanner<D>>(const PlannerDef&, const RobotDef&, Environment<D>&)>;

// Who plans the steps. make2 / make3 are called whenever the team changes (a fresh planner).
struct PlannerSource {
  std::string mode = "centralized";  // summary.json "mode"
  std::string network;               // summary.json "network" ("" for none)
  PlannerFactory<2> make2;
  PlannerFactory<3> make3;
  // Called with the team size after placement, before anything is written (InputError to refuse).
  std::function<void(int team)> validate;
  // The most pushes per step these planners plan (0 = any): the decentralized and DDS runtimes
  // plan one push per step until they plan several (the scenario's `auto` resolves to this).
  int max_pushes = 0;
  // plan() depends on the positions alone (the centralized Planner): a step may be planned while
  // the one before is certified (MissionDef::overlap_certificate).
  bool plans_ahead = false;
};

struct SessionOptions {
  std::string out;  // run folder (created); "" writes none
  bool certify = true;
  int trajectory_every = 1;  // RunMeta::trajectory_every
  std::string version;       // recorded in the run folder
  const std::atomic<bool>* interrupt = nullptr;  // raised: the mission ends `interrupted`
  // Scenario and mission warnings (a refused insertion, a map note), one line each.
  std::function<void(const std::string&)> on_warning;
};

// One recorded step, robot ids throughout; points are dim() doubles, moves in execution order.
struct StepResult {
  int step = 0;
  PlanStatus status = PlanStatus::FixedPoint;
  FrontierKind kind = FrontierKind::Fence;
  bool recorded = false;  // false: the step that ended the mission without moving anything
  bool bridge = false;
  std::vector<double> frontier;
  std::vector<int> simplex, viewers, path;  // path: tail -> head
  int tail = -1;
  // Every push's moves in sequential order (the fields above describe push 0).
  std::vector<int> move_robot;                 // [k]
  std::vector<double> move_from, move_to;      // [k * dim + d]
  std::vector<int> move_push;                  // [k]: which push
  std::vector<double> move_t_start, move_t_end;  // [k]: seconds from the step's start
  int pushes = 0;
  struct Push {  // push 1, 2, ...
    FrontierKind kind = FrontierKind::Fence;
    std::vector<double> frontier;
    std::vector<int> simplex, viewers, path;
    int tail = -1;
  };
  std::vector<Push> later;
  int comm_components = 0, sensing_components = 0, motion_components = 0;
  int num_fences = 0, candidates_examined = 0;
  std::uint64_t messages = 0;  // decentralized and DDS modes
  StepStats stats;
};

class Session {
 public:
  // Loads the world, places the team, writes the run folder's headers (when options.out is set)
  // and certifies the initial configuration. InputError for bad input.
  Session(const Scenario& scenario, const SessionOptions& options, PlannerSource source);
  ~Session();
  Session(Session&&) noexcept;
  Session& operator=(Session&&) noexcept;

  int dim() const;
  int robots() const;      // every robot by id, failed and inserted ones included
  int step_count() const;  // steps recorded
  bool done() const;       // no further step will run
  MissionStatus status() const;  // final once done()
  // robots() x dim() doubles, row-major, by robot id; valid until the next step().
  std::span<const double> positions() const;
  std::span<const RobotState> states() const;
  std::vector<double> goal() const;  // the current goal (goal events move it)
  double goal_radius() const;
  const std::string& dir() const;  // "" without a run folder
  const Scenario& scenario() const;

  // Runs one step (a no-op result with recorded = false once done()).
  const StepResult& step();
  // Steps until done() or `max_steps` more steps (< 0: no limit) or until callback returns false
  // (the mission then ends `interrupted`), then finish(). The callback sees every step.
  const MissionSummary& run(int max_steps = -1,
                            const std::function<bool(const StepResult&)>& callback = {});
  // Ends the mission `interrupted` before its next step (no-op once done()).
  void stop();
  // Ends the mission: termination event, summary.json. Runs once; later calls return it.
  const MissionSummary& finish();
  // The text of summary.json for the summary so far (final after finish()), also without a
  // run folder.
  std::string summary_json() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- Scenario-to-mission helpers (shared by the session, `ripsnav agent` and the benches) -----

// A scenario's coordinate list (D values, checked by the scenario loader) as a point.
template <int D>
Vec<D> scenario_point(const std::vector<double>& v) {
  Vec<D> p;
  for (int d = 0; d < D; ++d) p[d] = v[static_cast<std::size_t>(d)];
  return p;
}

// The planner parameters of a scenario.
PlannerDef planner_def(const Scenario& s);
// The scenario's starting team: placed by robots.count/density/seed, or read from its positions
// file. InputError naming the scenario key when placement fails.
template <int D>
std::vector<Vec<D>> initial_positions(const Scenario& s, Environment<D>& env);
// The scenario's events in the mission's terms (InputError for a fail id that can never exist).
template <int D>
std::vector<MissionEvent<D>> mission_events(const Scenario& s, std::int64_t initial);
// The scenario's heuristic toward `goal` (geodesic over env, or Euclidean).
template <int D>
std::unique_ptr<GoalHeuristic<D>> scenario_heuristic(const Scenario& s, Environment<D>& env,
                                                     const Vec<D>& goal);

// The scenario file's stem ("thesis-dense" for the built-in one).
std::string scenario_name(const Scenario& s);
// runs/<scenario>-s<seed>-<UTC timestamp> (a suffix -2, -3, ... when it exists).
std::string default_run_dir(const Scenario& s, std::uint64_t seed);
// scenario.resolved.yaml: every default filled in, headed by the ripsnav version.
void write_resolved_scenario(const std::string& path, const Scenario& s, const std::string& version);

}  // namespace ripsnav
