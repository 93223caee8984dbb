// The mission runner (mission.hpp): MissionRun's step loop, and run_mission over it.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <cmath>
#include <limits>

#include "coordination/mission/mission.hpp"
#include "coordination/mission/mission_team.hpp"
#include "coordination/mission/schedule.hpp"
#include "geometry/assert.hpp"

namespace ripsnav {
namespace {

using detail::EventEffects;
using detail::EventRunner;
using detail::Team;

template <int D>
double mean_distance(std::span<const Vec<D>> pos, const Vec<D>& g, double* max_out = nullptr) {
  double s = 0, mx = 0;
  for (const auto& p : pos) {
    const double d = (p - g).norm();
    s += d;
    mx = std::max(mx, d);
  }
  if (max_out) *max_out = mx;
  return pos.empty() ? 0.0 : s / static_cast<double>(pos.size());
}

template <int D>
double min_clearance(std::span<const Vec<D>> pos, const Environment<D>& env) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : pos) best = std::min(best, env.clearance(p));
  return best;
}

// Per-robot values of a function of position alone (clearance, heuristic), re-evaluated only
// where the position changed: a step moves one path, and at 10k robots evaluating every robot
// every step was a fifth of a late step. Same values, summed in the same order: bit-identical.
template <int D>
class PositionMemo {
 public:
  template <class F>
  std::span<const double> values(std::span<const Vec<D>> pos, std::uint64_t fn, F&& f) {
    if (fn != fn_ || at_.size() != pos.size()) {
      fn_ = fn;
      at_.assign(pos.size(), Vec<D>::Constant(std::numeric_limits<double>::quiet_NaN()));
      v_.assign(pos.size(), 0.0);
    }
    for (std::size_t i = 0; i < pos.size(); ++i)
      if (!(at_[i] == pos[i])) {  // NaN never equals: evaluated once
        v_[i] = f(pos[i]);
        at_[i] = pos[i];
      }
    return v_;
  }

 private:
  std::uint64_t fn_ = 0;  // which function: the values are dropped when it changes
  std::vector<Vec<D>> at_;
  std::vector<double> v_;
};

// Robots inside the closed goal ball (plain double: a reporting rule, not a safety one).
template <int D>
int count_within(std::span<const Vec<D>> pos, const Vec<D>& goal, double radius) {
  int n = 0;
  for (const auto& p : pos) n += (p - goal).squaredNorm() <= radius * radius;
  return n;
}

// The goal region's radius for heuristic h: auto geodesic regions hold the team's measure.
template <int D>
double region_radius(const MissionDef<D>& def, const GoalHeuristic<D>& h) {
  if (def.goal_region != GoalRegion::Geodesic || def.goal_region_team < 1) return def.goal_radius;
  const std::optional<double> v = h.value_holding(def.goal_region_team, def.goal_region_spacing);
  return v ? *v + def.goal_region_spacing : def.goal_radius;
}

// The plan speaks planner indices; the sink and the certificate speak robot ids.
template <int D>
void to_robot_ids(StepPlan<D>& plan, const std::vector<int>& ids) {
  const auto map = [&](int& v) {
    if (v >= 0) v = ids[static_cast<std::size_t>(v)];
  };
  map(plan.tail);
  for (int& v : plan.path) map(v);
  for (int& v : plan.simplex) map(v);
  for (int& v : plan.viewers) map(v);
  for (int& v : plan.key.simplex) map(v);
  for (Move<D>& mv : plan.moves) map(mv.robot);
  for (PushPlan<D>& p : plan.later) {
    map(p.tail);
    for (int& v : p.path) map(v);
    for (int& v : p.simplex) map(v);
    for (int& v : p.viewers) map(v);
    for (int& v : p.key.simplex) map(v);
  }
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

template <int D>
struct MissionRun<D>::State {
  State(const MissionDef<D>& d, Environment<D>& e, const GoalHeuristic<D>& h, CertifyFn<D> c,
        MissionSink<D>& s, const std::atomic<bool>* i, HeuristicFn<D> hf)
      : def(d), env(e), certify(std::move(c)), sink(s), interrupt(i), heuristic_for(std::move(hf)),
        tenv(e, d.robot.radius, d.planner.R), goal(d.goal), hc(&h), events(d, e, team, s) {}

  const MissionDef<D>& def;
  Environment<D>& env;
  CertifyFn<D> certify;
  MissionSink<D>& sink;
  const std::atomic<bool>* interrupt;
  HeuristicFn<D> heuristic_for;

  MissionSummary sum;
  Team<D> team;
  TeamEnvironment<D> tenv;
  Vec<D> goal;
  std::unique_ptr<GoalHeuristic<D>> owned_h;  // the heuristic of a moved goal
  const GoalHeuristic<D>* hc;
  std::unique_ptr<StepPlanner<D>> planner;
  double msg_per_robot_sum = 0;
  int msg_steps = 0;
  EventRunner<D> events;
  std::uint64_t h_changes = 0;  // goal events so far (a new heuristic each)
  SeparationTracker<D> separation;  // steps.csv's min_separation, incrementally
  double best_team = std::numeric_limits<double>::infinity();
  int best_step = 0;
  bool corridor = false;
  std::vector<Vec<D>> before;
  std::vector<Vec<D>> start;  // the initial positions (the makespan's lower bound)
  const std::vector<Move<D>> no_moves;
  Scheduler<D> scheduler;
  PositionMemo<D> clearance_of, h_of;
  // After failures, when partitioned: the components for the certificate.
  std::vector<int> groups;
  int step_no = 0;  // the last step run
  bool over = false, finished = false;
  StepPlan<D> last_plan;
  StepStats last_stats;
  double radius = region_radius(def, *hc);  // the goal region's, for the current goal
  // The next step's plan, made while this step was certified (MissionDef::overlap_certificate),
  // with its planning time and the positions it was made from.
  StepPlan<D> ahead;
  double ahead_ms = 0;
  std::vector<Vec<D>> ahead_pos;
  bool have_ahead = false;
  bool plans_ahead(int step) const {
    return def.overlap_certificate && def.certify && certify && def.events.empty() &&
           step < def.max_steps && planner != nullptr;
  }

  // The robots' distances to the goal in the region's metric (active robots, planner order).
  std::span<const double> goal_distances() {
    if (def.goal_region == GoalRegion::Geodesic)
      return h_of.values(team.apos, 1 + h_changes, [&](const Vec<D>& p) { return hc->value(p); });
    dist_scratch.resize(team.apos.size());
    for (std::size_t i = 0; i < team.apos.size(); ++i) dist_scratch[i] = (team.apos[i] - goal).norm();
    return dist_scratch;
  }
  std::vector<double> dist_scratch;

  EventEffects<D> apply(int step);
  void fill_stats(StepStats& st);
  CertifyResult<D> certified(int step, std::span<const Vec<D>> b, std::span<const Move<D>> moves,
                             StepStats& st, const TeamFlags& flags);
  void report_violation(int step, const CertifyResult<D>& cr, std::span<const Vec<D>> b);
  void still_step(int step, const TeamFlags& flags);
  bool ends_after_failure(int step);
  void run_step(int step);
  CertifyResult<D> settle(int step, StepPlan<D>& plan, StepStats& st, const TeamFlags& flags);
  double schedule(std::span<const Vec<D>> start, std::span<Move<D>> moves);
  void record(const StepPlan<D>& plan, const StepStats& st) {
    sink.step(plan, st, team.pos, team.state);
    last_plan = plan;
    last_stats = st;
  }
};

template <int D>
EventEffects<D> MissionRun<D>::State::apply(int step) {
  const EventEffects<D> eff = events.apply(step);
  if (eff.goal) {
    RIPSNAV_ASSERT(static_cast<bool>(heuristic_for), "goal events need heuristic_for");
    goal = eff.new_goal;
    owned_h = heuristic_for(goal);
    hc = owned_h.get();
    ++h_changes;
    radius = region_radius(def, *hc);
    if (planner) planner->set_heuristic(hc);
  }
  if (eff.team) {
    team.refresh();
    tenv.set_failed(team.failed);
    planner.reset();  // a fresh planner: its incremental state assumes the same robots
  }
  return eff;
}

template <int D>
void MissionRun<D>::State::fill_stats(StepStats& st) {
  const double R = def.planner.R;
  st.min_separation = separation.update(team.pos, R);
  st.min_clearance = std::numeric_limits<double>::infinity();
  for (const double c : clearance_of.values(team.pos, 1, [&](const Vec<D>& p) { return env.clearance(p); }))
    st.min_clearance = std::min(st.min_clearance, c);
  st.active = team.num_active();
  if (def.goal_region == GoalRegion::Geodesic) {
    st.near_goal = 0;
    for (const double v : goal_distances()) st.near_goal += v <= radius;
  } else {
    st.near_goal = count_within<D>(team.apos, goal, radius);
  }
  sum.min_separation = std::min(sum.min_separation, st.min_separation);
  sum.min_clearance = std::min(sum.min_clearance, st.min_clearance);
}

// The certificate's verdict on a step (clean when certification is off).
template <int D>
CertifyResult<D> MissionRun<D>::State::certified(int step, std::span<const Vec<D>> b,
                                                 std::span<const Move<D>> moves, StepStats& st,
                                                 const TeamFlags& flags) {
  CertifyResult<D> cr;
  if (def.certify && certify) {
    const auto tc = std::chrono::steady_clock::now();
    cr = certify(step, b, moves, team.pos, flags);
    st.certify_ms = ms_since(tc);
    sum.certify_ms_total += st.certify_ms;
  }
  return cr;
}

template <int D>
void MissionRun<D>::State::report_violation(int step, const CertifyResult<D>& cr,
                                            std::span<const Vec<D>> b) {
  ++sum.violations;
  sink.violation(step, cr, b, team.pos);
  sink.event(R"({"event":"violation","step":)" + std::to_string(step) + R"(,"kind":")" + cr.kind +
             "\"}");
  sum.status = MissionStatus::Violation;
}

// A step where events changed the team and the mission ends before anything moves: recorded
// (no moves) so the trajectory shows the change, and certified with `flags`.
template <int D>
void MissionRun<D>::State::still_step(int step, const TeamFlags& flags) {
  StepStats st;
  st.step = step;
  fill_stats(st);
  const CertifyResult<D> cr = certified(step, team.pos, no_moves, st, flags);
  record(StepPlan<D>{}, st);
  sum.steps = step;
  if (!cr.ok) report_violation(step, cr, team.pos);
}

// After failures: no active robot left (stalled) or a split sensing graph (partitioned) ends
// the mission; when partitioned, `groups` holds the components for the certificate.
template <int D>
bool MissionRun<D>::State::ends_after_failure(int step) {
  if (team.ids.empty()) {
    sink.event(R"({"event":"no_active_robots","step":)" + std::to_string(step) + "}");
    sum.status = MissionStatus::Stalled;
    return true;
  }
  groups = sensing_components<D>(team.pos, team.active, def.planner.R, env);
  const int c = 1 + *std::max_element(groups.begin(), groups.end());
  if (c == 1) {
    groups.clear();
    return false;
  }
  sink.event(R"({"event":"partitioned","step":)" + std::to_string(step) + R"(,"components":)" +
             std::to_string(c) + "}");
  sum.status = MissionStatus::Partitioned;
  return true;
}

// Sets the moves' times (robot ids; start = every body at the step's start) and returns the
// step's length.
template <int D>
double MissionRun<D>::State::schedule(std::span<const Vec<D>> start, std::span<Move<D>> moves) {
  return scheduler.set_times(start, moves, def.robot.radius, def.robot.max_speed,
                             def.motion == MotionMode::Concurrent);
}

// One step of the loop; sets `over` where the mission ends.
// The schedule, the statistics and the verdict of this step (nothing the planner reads); with
// plans_ahead, on a thread of their own while the next step is planned from the positions
// this one leaves, the planner leaving that thread a core.
template <int D>
CertifyResult<D> MissionRun<D>::State::settle(int step, StepPlan<D>& plan, StepStats& st,
                                              const TeamFlags& flags) {
  const auto verdict = [&] {
    st.duration_s = schedule(before, plan.moves);
    fill_stats(st);
    return certified(step, before, plan.moves, st, flags);
  };
  if (!plans_ahead(step)) return verdict();
  std::atomic<bool> certifying{true};
  std::future<CertifyResult<D>> settled = std::async(std::launch::async, [&] {
    CertifyResult<D> r = verdict();
    certifying.store(false, std::memory_order_relaxed);
    return r;
  });
  const auto t0 = std::chrono::steady_clock::now();
  planner->share_cores_with(&certifying);
  ahead = planner->plan(team.apos);
  planner->share_cores_with(nullptr);
  ahead_ms = ms_since(t0);
  ahead_pos = team.apos;
  have_ahead = true;
  return settled.get();
}

template <int D>
void MissionRun<D>::State::run_step(int step) {
  step_no = step;
  const EventEffects<D> eff = apply(step);
  if (eff.failed && ends_after_failure(step)) {
    still_step(step, {team.active, groups});
    over = true;
    return;
  }
  if (eff.team || eff.goal) {
    // The team's mean heuristic distance is not comparable across the change.
    best_team = std::numeric_limits<double>::infinity();
    best_step = step;
  }
  if (!planner) {
    RIPSNAV_ASSERT(static_cast<bool>(def.make_planner), "MissionDef::make_planner is required");
    planner = def.make_planner(tenv);
    planner->set_heuristic(hc);
  }
  StepPlan<D> plan;
  StepStats st;
  st.step = step;
  if (have_ahead && !eff.team && !eff.goal && ahead_pos == team.apos) {
    plan = std::move(ahead);  // planned from these positions while step - 1 was certified
    st.compute_ms = ahead_ms;
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    plan = planner->plan(team.apos);
    st.compute_ms = ms_since(t0);
  }
  have_ahead = false;
  sum.compute_ms_total += st.compute_ms;
  if (plan.decentralized) {
    sum.messages_total += plan.net.messages;
    msg_per_robot_sum += static_cast<double>(plan.net.messages) / std::max(1, plan.net.robots);
    ++msg_steps;
    sum.messages_per_robot_per_step = msg_per_robot_sum / msg_steps;
  }
  if (plan.status == PlanStatus::Cancelled) {
    ++sum.cancelled_steps;
    sink.event(R"({"event":"cancelled","step":)" + std::to_string(step) + "}");
  }
  if (plan.status == PlanStatus::FixedPoint) {
    double mean = 0;
    bool any_in = false;
    for (const double v : goal_distances()) {
      mean += v;
      any_in = any_in || v <= radius;
    }
    mean /= static_cast<double>(std::max<std::size_t>(1, team.apos.size()));
    sum.status = mean <= radius ? MissionStatus::Reached
                 : any_in               ? MissionStatus::Rendezvous
                                        : MissionStatus::Stalled;
    sink.event(R"({"event":"fixed_point","step":)" + std::to_string(step) + "}");
    if (eff.team) still_step(step, {team.active, {}});
    over = true;
    return;
  }
  const bool deg = plan.kind != FrontierKind::Fence;
  if (plan.status == PlanStatus::Moved && deg != corridor) {
    corridor = deg;
    sink.event(std::string(R"({"event":")") + (deg ? "corridor_entered" : "corridor_left") +
               R"(","step":)" + std::to_string(step) + R"(,"kind":")" + to_string(plan.kind) + "\"}");
  }
  if (plan.bridge) sink.event(R"({"event":"bridge","step":)" + std::to_string(step) + "}");
  before = team.pos;
  for (const Move<D>& mv : plan.moves) {
    team.apos[static_cast<std::size_t>(mv.robot)] = mv.to;
    team.pos[static_cast<std::size_t>(team.ids[static_cast<std::size_t>(mv.robot)])] = mv.to;
  }
  to_robot_ids<D>(plan, team.ids);
  st.pushes = push_count(plan);
  sum.pushes_total += st.pushes;
  sum.steps = step;
  const TeamFlags flags{team.active, {}};
  const CertifyResult<D> cr = settle(step, plan, st, flags);
  sum.makespan_s += st.duration_s;
  record(plan, st);
  if (!cr.ok) {
    report_violation(step, cr, before);
    over = true;
    return;
  }
  if (def.stop_when_gathered && st.near_goal == st.active) {
    sum.status = MissionStatus::Reached;
    sink.event(R"({"event":"gathered","step":)" + std::to_string(step) + "}");
    over = true;
    return;
  }
  double mean_h = 0;
  for (const double v : h_of.values(team.apos, 1 + h_changes, [&](const Vec<D>& p) { return hc->value(p); }))
    mean_h += v;
  mean_h /= static_cast<double>(team.apos.size());
  const int window = def.stall_window > 0 ? def.stall_window : std::max(200, 4 * st.active);
  if (mean_h < best_team - def.planner.eta) {
    best_team = mean_h;
    best_step = step;
  } else if (step - best_step >= window) {
    sum.status = MissionStatus::Stalled;
    sink.event(R"({"event":"oscillation","step":)" + std::to_string(step) + "}");
    over = true;
  }
}

template <int D>
MissionRun<D>::MissionRun(const MissionDef<D>& def, Environment<D>& env, const GoalHeuristic<D>& h,
                          std::vector<Vec<D>> pos, CertifyFn<D> certify, MissionSink<D>& sink,
                          const std::atomic<bool>* interrupt, HeuristicFn<D> heuristic_for)
    : s_(std::make_unique<State>(def, env, h, std::move(certify), sink, interrupt,
                                 std::move(heuristic_for))) {
  State& s = *s_;
  s.team.pos = std::move(pos);
  s.team.state.assign(s.team.pos.size(), RobotState::Active);
  s.team.active.assign(s.team.pos.size(), 1);
  s.team.refresh();
  sink.event(R"({"event":"start","robots":)" + std::to_string(s.team.pos.size()) + "}");
  const EventEffects<D> first = s.apply(0);  // step-0 events shape the initial configuration
  sink.begin(s.team.pos, s.team.state);
  s.start = s.team.pos;
  s.sum.min_separation = s.separation.update(s.team.pos, def.planner.R);
  s.sum.min_clearance = min_clearance<D>(s.team.pos, env);
  s.sum.status = MissionStatus::MaxSteps;
  if (first.failed && s.ends_after_failure(0)) {
    // Step 0 was recorded by begin(); certify it with the declared groups.
    StepStats st;
    const CertifyResult<D> cr = s.certified(0, s.team.pos, s.no_moves, st, {s.team.active, s.groups});
    if (!cr.ok) s.report_violation(0, cr, s.team.pos);
    s.over = true;
  }
  s.over = s.over || def.max_steps < 1;
}

template <int D>
MissionRun<D>::~MissionRun() = default;

template <int D>
bool MissionRun<D>::step() {
  State& s = *s_;
  if (s.over) return false;
  if (s.interrupt && s.interrupt->load()) {
    s.sum.status = MissionStatus::Interrupted;
    s.over = true;
    return false;
  }
  s.run_step(s.step_no + 1);
  if (s.step_no >= s.def.max_steps) s.over = true;  // status stays MaxSteps unless set
  return true;
}

template <int D>
void MissionRun<D>::stop() {
  if (s_->over) return;
  s_->sum.status = MissionStatus::Interrupted;
  s_->over = true;
}

template <int D>
const MissionSummary& MissionRun<D>::finish() {
  State& s = *s_;
  if (s.finished) return s.sum;
  s.finished = s.over = true;
  // The planner ends with the mission: DDS's sends QUIT now, so that its agent processes exit
  // (and print their profile) within the caller's grace period instead of being killed.
  s.planner.reset();
  Team<D>& team = s.team;
  s.sum.robots = static_cast<int>(team.pos.size());
  s.sum.goal.assign(s.goal.data(), s.goal.data() + D);
  s.sum.final_mean_distance =
      mean_distance<D>(team.apos.empty() ? team.pos : team.apos, s.goal, &s.sum.final_max_distance);
  s.sum.goal_region = s.def.goal_region;
  s.sum.goal_radius = s.radius;
  double region_sum = 0;
  for (const double v : s.goal_distances()) region_sum += v;
  s.sum.final_mean_goal_distance = team.apos.empty() ? 0.0 : region_sum / static_cast<double>(team.apos.size());
  if (s.def.events.empty()) {
    double lb = 0;
    for (std::size_t i = 0; i < team.pos.size(); ++i) {
      // A geodesic region lies inside the ball of its radius (a path is never shorter than the
      // straight line), so the ball's bound holds for both.
      const double left = std::max(s.radius, (team.pos[i] - s.goal).norm());
      lb = std::max(lb, ((s.start[i] - s.goal).norm() - left) / s.def.robot.max_speed);
    }
    s.sum.makespan_lower_bound_s = lb;
  }
  s.sink.event(std::string(R"({"event":"termination","status":")") + to_string(s.sum.status) +
               R"(","steps":)" + std::to_string(s.sum.steps) + "}");
  s.sink.finish(s.sum);
  return s.sum;
}

template <int D>
bool MissionRun<D>::over() const { return s_->over; }
template <int D>
const MissionSummary& MissionRun<D>::summary() const { return s_->sum; }
template <int D>
int MissionRun<D>::steps() const { return s_->sum.steps; }
template <int D>
std::span<const Vec<D>> MissionRun<D>::positions() const { return s_->team.pos; }
template <int D>
std::span<const RobotState> MissionRun<D>::states() const { return s_->team.state; }
template <int D>
const StepPlan<D>& MissionRun<D>::last_plan() const { return s_->last_plan; }
template <int D>
const StepStats& MissionRun<D>::last_stats() const { return s_->last_stats; }
template <int D>
const Vec<D>& MissionRun<D>::goal() const { return s_->goal; }

template <int D>
double MissionRun<D>::goal_radius() const { return s_->radius; }

template <int D>
MissionSummary run_mission(const MissionDef<D>& def, Environment<D>& env, const GoalHeuristic<D>& h,
                           std::vector<Vec<D>> pos, const CertifyFn<D>& certify,
                           MissionSink<D>& sink, const std::atomic<bool>* interrupt,
                           const HeuristicFn<D>& heuristic_for) {
  MissionRun<D> run(def, env, h, std::move(pos), certify, sink, interrupt, heuristic_for);
  while (run.step()) {
  }
  return run.finish();
}

template class MissionRun<2>;
template class MissionRun<3>;
template MissionSummary run_mission<2>(const MissionDef<2>&, Environment<2>&,
                                       const GoalHeuristic<2>&, std::vector<Vec2>,
                                       const CertifyFn<2>&, MissionSink<2>&,
                                       const std::atomic<bool>*, const HeuristicFn<2>&);
template MissionSummary run_mission<3>(const MissionDef<3>&, Environment<3>&,
                                       const GoalHeuristic<3>&, std::vector<Vec3>,
                                       const CertifyFn<3>&, MissionSink<3>&,
                                       const std::atomic<bool>*, const HeuristicFn<3>&);

}  // namespace ripsnav
