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
//  * a failure split the sensing graph of the active robots         -> partitioned
//  * every robot failed                                            -> stalled
//  * an interrupt flag was raised (SIGINT)                         -> interrupted
// "Every robot", "mean distance" and "team" mean the active robots: failed ones stand still.
//
// Events (MissionEvent) apply at the start of their step, before it is planned, in list order;
// step-0 events apply to the initial configuration before it is recorded. Robots keep their ids
// for the whole mission: failed robots stay in every position vector (state Failed), inserted ones
// get the next ids. The planner is given the active robots only, renumbered 0..n-1 in id order,
// over a TeamEnvironment that adds the failed bodies to the world (they block sight and take up
// space); its plans are mapped back to robot ids before the sink and the certificate see them.
#pragma once
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "coordination/mission/certificate.hpp"
#include "coordination/mission/defs.hpp"
#include "coordination/mission/environment.hpp"
#include "coordination/mission/heuristic.hpp"
#include "coordination/mission/step_plan.hpp"
#include "geometry/point_grid.hpp"
#include "coordination/mission/run_io.hpp"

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

enum class MissionEventKind : std::uint8_t { Fail, Insert, Goal };

// A scenario event (maps/scenario.hpp) in the mission's terms.
template <int D>
struct MissionEvent {
  MissionEventKind kind = MissionEventKind::Fail;
  int step = 0;
  std::vector<int> robots;        // Fail: these ids; empty = `count` random active robots
  std::vector<Vec<D>> positions;  // Insert: these centres; empty = `count` placed next to the team
  int count = 0;
  Vec<D> goal = Vec<D>::Zero();  // Goal: the new goal position
};

template <int D>
struct MissionDef {
  PlannerDef planner;
  RobotDef robot;
  Vec<D> goal = Vec<D>::Zero();
  double goal_radius = 30.0;  // resolved (auto is resolved by goal_radius_auto)
  // Inside the goal: a straight distance (ball) or a heuristic value (geodesic) <= the radius.
  GoalRegion goal_region = GoalRegion::Ball;
  // > 0 with a geodesic region: the radius is auto, the heuristic's
  // value_holding(goal_region_team, goal_region_spacing) plus the spacing, for the initial goal
  // and again for every goal event (goal_radius is the fallback of a heuristic without a field).
  std::int64_t goal_region_team = 0;
  double goal_region_spacing = 0.0;
  int max_steps = 5000;
  bool certify = true;
  // Certify step t (with its schedule and statistics) on a second thread while the planner plans
  // step t + 1 from the positions t leaves; t's verdict still comes before t + 1 is applied, and a
  // plan made ahead of a failed step is dropped, so every output is the same. Only for a mission
  // without events and a planner that depends on nothing but the positions (the centralized one).
  bool overlap_certificate = false;
  // Concurrent: every move gets its times from the schedule rule (schedule.hpp); sequential: one
  // move after the other (the thesis's push), each as soon as the one before ended.
  MotionMode motion = MotionMode::Concurrent;
  // End `reached` as soon as the whole team is inside the goal ball (the thesis's "steps to the
  // goal"); false runs on until the planner's fixed point (the team packs around the goal).
  bool stop_when_gathered = true;
  int stall_window = 0;  // 0 = auto: max(200, 4 N), N = active robots
  std::vector<MissionEvent<D>> events;
  // Random fail / insert picks: one Rng stream per (event_seed, step, event index), so adding an
  // event does not change the picks of the others.
  std::uint64_t event_seed = 1;
  int insert_attempts = 64;  // per robot of an insert `count`: candidate points tried
  // The planner of every step (required): the centralized Planner, the decentralized runtime
  // (coordination/decentralized.hpp) or the DDS world's. Called again whenever the team changes.
  // Not defaulted here, so that the mission runner links no planner (ripsnav::mission).
  std::function<std::unique_ptr<StepPlanner<D>>(Environment<D>& env)> make_planner;
};

// Radius of a disc (ball in 3D) holding n robots at lattice spacing s = R - delta, times slack:
// 2D: sqrt(n * (sqrt(3)/2) s^2 / pi) * slack; 3D: cbrt(n * s^3 / sqrt(2) * 3 / (4 pi)) * slack.
double goal_radius_auto(int dim, int n, double spacing, double slack = 1.5);

struct StepStats {
  int step = 0;
  double compute_ms = 0.0;   // planning only
  double certify_ms = 0.0;
  double duration_s = 0.0;   // the schedule's length (largest t_end), seconds
  int pushes = 0;            // pushes of the step
  double min_separation = 0.0;  // after the step
  double min_clearance = 0.0;   // after the step
  int active = 0;               // active robots after the step
  int near_goal = 0;            // of them, inside the (current) goal ball
};

struct MissionSummary {
  MissionStatus status = MissionStatus::MaxSteps;
  int steps = 0;
  int robots = 0;                    // every robot that took part (inserted ones included)
  std::vector<double> goal;          // the goal at the end (goal events move it)
  double final_mean_distance = 0.0;  // active robots
  // The goal region at the end (goal events move it; an auto geodesic radius follows the goal)
  // and the active robots' mean distance in its metric (the heuristic's value for geodesic).
  GoalRegion goal_region = GoalRegion::Ball;
  double goal_radius = 0.0;
  double final_mean_goal_distance = 0.0;
  double final_max_distance = 0.0;
  double makespan_s = 0.0;  // the sum of the step durations
  // max over robots of max(0, |s_i - g| - max(goal_radius, |f_i - g|)) / max_speed (start s,
  // final f, goal g); unset when the mission has events (the team or the goal changed).
  std::optional<double> makespan_lower_bound_s;
  int pushes_total = 0;
  double compute_ms_total = 0.0;
  double certify_ms_total = 0.0;
  int violations = 0;
  double min_separation = 0.0;  // over the whole mission
  double min_clearance = 0.0;
  // Decentralized runs: transmissions over the mission, and their mean per robot and step.
  std::uint64_t messages_total = 0;
  double messages_per_robot_per_step = 0.0;
  int cancelled_steps = 0;  // steps the runtime could not finish (nobody moved)
};

// A certificate check of one step: returns a description of the first violation, if any.
template <int D>
struct CertifyResult {
  bool ok = true;
  std::string kind;
  std::vector<int> robots;
  std::string detail;
};
// Positions are every robot's (failed ones included); team.active marks the active robots, and
// team.partition is set only on the step that ends a mission `partitioned` (its groups).
template <int D>
using CertifyFn = std::function<CertifyResult<D>(
    int step, std::span<const Vec<D>> before, std::span<const Move<D>> moves,
    std::span<const Vec<D>> after, const TeamFlags& team)>;

// The heuristic for a new goal (goal events).
template <int D>
using HeuristicFn = std::function<std::unique_ptr<GoalHeuristic<D>>(const Vec<D>& goal)>;

// Receives the mission as it runs. Positions and states cover every robot by id; a step whose
// plan has status FixedPoint and no moves is one where events changed the team and the mission
// then ended before anything moved (partition, fixed point): it is recorded so that the change
// shows in the trajectory.
template <int D>
class MissionSink {
 public:
  virtual ~MissionSink() = default;
  virtual void begin(std::span<const Vec<D>> pos, std::span<const RobotState> state) = 0;
  virtual void step(const StepPlan<D>& plan, const StepStats& st, std::span<const Vec<D>> pos,
                    std::span<const RobotState> state) = 0;
  virtual void event(const std::string& json_object) = 0;
  // A one-line note for the user (a refused insertion, a fail id naming no active robot).
  virtual void warning(const std::string& /*message*/) {}
  virtual void violation(int step, const CertifyResult<D>& v, std::span<const Vec<D>> before,
                         std::span<const Vec<D>> after) = 0;
  virtual void finish(const MissionSummary& s) = 0;
};

// A mission run one step at a time: the constructor applies step 0's events and records the
// initial configuration; each step() applies the step's events, plans, executes, certifies and
// reports to the sink; finish() ends it (termination event, sink.finish). `h` is the heuristic for
// def.goal; heuristic_for builds one per goal event (required when def.events has any). env, h,
// sink and interrupt must outlive the run.
template <int D>
class MissionRun {
 public:
  MissionRun(const MissionDef<D>& def, Environment<D>& env, const GoalHeuristic<D>& h,
             std::vector<Vec<D>> pos, CertifyFn<D> certify, MissionSink<D>& sink,
             const std::atomic<bool>* interrupt = nullptr, HeuristicFn<D> heuristic_for = {});
  ~MissionRun();
  MissionRun(const MissionRun&) = delete;
  MissionRun& operator=(const MissionRun&) = delete;

  // Runs the next step; false (nothing run) once the mission is over.
  bool step();
  // Ends the mission `interrupted` before its next step (no-op once over).
  void stop();
  bool over() const;
  // The summary so far; final after finish(). finish() runs once (later calls return it).
  const MissionSummary& summary() const;
  const MissionSummary& finish();
  int steps() const;  // steps recorded so far
  // Every robot by id (failed ones included) and its state.
  std::span<const Vec<D>> positions() const;
  std::span<const RobotState> states() const;
  // The last recorded step's plan (robot ids) and statistics; step 0 before any step ran.
  const StepPlan<D>& last_plan() const;
  const StepStats& last_stats() const;
  const Vec<D>& goal() const;
  // The goal region's radius for the current goal (an auto geodesic one follows goal events).
  double goal_radius() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

// The whole mission: a MissionRun stepped to its end.
template <int D>
MissionSummary run_mission(const MissionDef<D>& def, Environment<D>& env, const GoalHeuristic<D>& h,
                           std::vector<Vec<D>> pos, const CertifyFn<D>& certify,
                           MissionSink<D>& sink, const std::atomic<bool>* interrupt = nullptr,
                           const HeuristicFn<D>& heuristic_for = {});

// The world as the planner of a team with failed robots must see it: the failed bodies are added
// to the obstacles. A body fits only >= 2r from every failed centre, a move only if its segment
// stays >= 2r from them (exactly 2r is clean, as between robots: the certificate's rule), and a
// sight line is blocked by a failed body it touches (distance <= r), as by any robot body.
// sensing() gets the active robots' positions and appends the failed bodies before asking the
// world. clearance() stays the obstacle clearance (reporting).
template <int D>
class TeamEnvironment final : public Environment<D> {
 public:
  // `world` must outlive this object.
  TeamEnvironment(Environment<D>& world, double robot_radius, double R);
  void set_failed(std::span<const Vec<D>> failed);  // copied
  bool body_fits(const Vec<D>& p) const override;
  bool swept_clear(const Vec<D>& a, const Vec<D>& b) const override;
  bool sight_clear(const Vec<D>& a, const Vec<D>& b) const override;
  void sensing(std::span<const Vec<D>> pos, std::span<const std::array<int, 2>> edges,
               std::vector<std::uint8_t>& los) override;
  double clearance(const Vec<D>& p) const override { return world_.clearance(p); }
  Vec<D> bounds_min() const override { return world_.bounds_min(); }
  Vec<D> bounds_max() const override { return world_.bounds_max(); }

 private:
  Environment<D>& world_;
  double r_, R_;
  std::vector<Vec<D>> failed_, all_;
  PointGrid<D> grid_;  // over failed_
};

// Component label per robot of the sensing graph of the active robots (pairs within R, decided
// exactly, whose segment `env` finds clear of obstacles and of every other body, failed ones
// included), -1 for failed robots; labels 0.. in order of the smallest member id. A failure can
// split it while the communication graph stays connected (a failed body still blocks the line
// between its neighbours), so this is the partition rule. `pos` are all bodies.
template <int D>
std::vector<int> sensing_components(std::span<const Vec<D>> pos,
                                    std::span<const std::uint8_t> active, double R,
                                    Environment<D>& env);

// Minimum pairwise centre distance (neighbours within R only; R if none) and minimum obstacle /
// bounds clearance of the bodies' centres, for reporting.
template <int D>
double min_separation(std::span<const Vec<D>> pos, double R, double probe = 0);

// min_separation(pos, R) of a team that moves a little at a time, the same value bit for bit:
// it keeps each robot's nearest neighbour within R and recomputes only the movers and the robots
// whose nearest neighbour moved (the others can only get closer to a mover), so a step that
// moves a few hundred of 10,000 robots costs their neighbourhoods, not the team. A new robot
// count or R starts over.
template <int D>
class SeparationTracker {
 public:
  double update(std::span<const Vec<D>> pos, double R);

 private:
  void nearest(std::span<const Vec<D>> pos, std::size_t i);
  std::vector<Vec<D>> prev_;
  std::vector<double> nn2_;  // squared distance to the nearest other robot within R, else inf
  std::vector<int> nn_;      // that robot, -1 if none
  std::vector<std::uint8_t> moved_;
  std::vector<std::size_t> redo_;
  PointGrid<D> grid_;
  double R_ = -1;
};

}  // namespace ripsnav
