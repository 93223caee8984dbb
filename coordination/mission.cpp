#include "coordination/mission.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "coordination/point_grid.hpp"

namespace ripsnav {

const char* to_string(MissionStatus s) {
  switch (s) {
    case MissionStatus::Reached: return "reached";
    case MissionStatus::Rendezvous: return "rendezvous";
    case MissionStatus::Stalled: return "stalled";
    case MissionStatus::MaxSteps: return "max_steps";
    case MissionStatus::Violation: return "violation";
    case MissionStatus::Partitioned: return "partitioned";
    case MissionStatus::Interrupted: return "interrupted";
  }
  return "?";
}

double goal_radius_auto(int dim, int n, double s, double slack) {
  if (dim == 2) return std::sqrt(n * (std::sqrt(3.0) / 2) * s * s / std::numbers::pi) * slack;
  return std::cbrt(n * s * s * s / std::sqrt(2.0) * 3 / (4 * std::numbers::pi)) * slack;
}

template <int D>
double min_separation(std::span<const Vec<D>> pos, double R) {
  PointGrid<D> idx;
  idx.build(pos, R);
  double best = R;
  const Vec<D> m = Vec<D>::Constant(R);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    idx.for_each_in_box(pos[i] - m, pos[i] + m, [&](int j) {
      if (static_cast<std::size_t>(j) > i) best = std::min(best, (pos[i] - pos[static_cast<std::size_t>(j)]).norm());
    });
  }
  return best;
}

namespace {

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

// Every robot inside the closed goal ball (plain double: a reporting rule, not a safety one).
template <int D>
bool all_within(const std::vector<Vec<D>>& pos, const Vec<D>& goal, double radius) {
  for (const auto& p : pos)
    if ((p - goal).squaredNorm() > radius * radius) return false;
  return !pos.empty();
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

template <int D>
MissionSummary run_mission(const MissionDef<D>& def, Environment<D>& env, const GoalHeuristic<D>& h,
                           std::vector<Vec<D>> pos, const CertifyFn<D>& certify,
                           MissionSink<D>& sink, const std::atomic<bool>* interrupt) {
  MissionSummary sum;
  sum.robots = static_cast<int>(pos.size());
  Planner<D> planner(def.planner, def.robot, env);
  planner.set_heuristic(&h);
  const int window = def.stall_window > 0 ? def.stall_window : std::max(200, 4 * sum.robots);
  sink.begin(pos);
  sink.event(R"({"event":"start","robots":)" + std::to_string(sum.robots) + "}");
  sum.min_separation = min_separation<D>(pos, def.planner.R);
  sum.min_clearance = min_clearance<D>(pos, env);
  double best_team = std::numeric_limits<double>::infinity();
  int best_step = 0;
  bool corridor = false;
  std::vector<Vec<D>> before;
  sum.status = MissionStatus::MaxSteps;
  for (int step = 1; step <= def.max_steps; ++step) {
    if (interrupt && interrupt->load()) {
      sum.status = MissionStatus::Interrupted;
      break;
    }
    const auto t0 = std::chrono::steady_clock::now();
    StepPlan<D> plan = planner.plan(pos);
    StepStats st;
    st.step = step;
    st.compute_ms = ms_since(t0);
    sum.compute_ms_total += st.compute_ms;
    if (plan.status == PlanStatus::FixedPoint) {
      const double mean = mean_distance<D>(pos, def.goal);
      bool any_in = false;
      for (const auto& p : pos) any_in = any_in || (p - def.goal).norm() <= def.goal_radius;
      sum.status = mean <= def.goal_radius ? MissionStatus::Reached
                   : any_in               ? MissionStatus::Rendezvous
                                          : MissionStatus::Stalled;
      sink.event(R"({"event":"fixed_point","step":)" + std::to_string(step) + "}");
      break;
    }
    const bool deg = plan.kind != FrontierKind::Fence;
    if (deg != corridor) {
      corridor = deg;
      sink.event(std::string(R"({"event":")") + (deg ? "corridor_entered" : "corridor_left") +
                 R"(","step":)" + std::to_string(step) + R"(,"kind":")" + to_string(plan.kind) + "\"}");
    }
    before = pos;
    for (const Move<D>& mv : plan.moves) {
      pos[static_cast<std::size_t>(mv.robot)] = mv.to;
      st.duration_s += (mv.to - mv.from).norm() / def.robot.max_speed;
    }
    sum.makespan_s += st.duration_s;
    sum.steps = step;
    st.min_separation = min_separation<D>(pos, def.planner.R);
    st.min_clearance = min_clearance<D>(pos, env);
    sum.min_separation = std::min(sum.min_separation, st.min_separation);
    sum.min_clearance = std::min(sum.min_clearance, st.min_clearance);
    CertifyResult<D> cr;
    if (def.certify && certify) {
      const auto tc = std::chrono::steady_clock::now();
      cr = certify(step, before, plan.moves, pos);
      st.certify_ms = ms_since(tc);
      sum.certify_ms_total += st.certify_ms;
    }
    sink.step(plan, st, pos);
    if (!cr.ok) {
      ++sum.violations;
      sink.violation(step, cr, before, pos);
      sink.event(R"({"event":"violation","step":)" + std::to_string(step) + R"(,"kind":")" + cr.kind + "\"}");
      sum.status = MissionStatus::Violation;
      break;
    }
    if (def.stop_when_gathered && all_within<D>(pos, def.goal, def.goal_radius)) {
      sum.status = MissionStatus::Reached;
      sink.event(R"({"event":"gathered","step":)" + std::to_string(step) + "}");
      break;
    }
    double team = 0;
    for (const auto& p : pos) team += h.value(p);
    team /= static_cast<double>(pos.size());
    if (team < best_team - def.planner.eta) {
      best_team = team;
      best_step = step;
    } else if (step - best_step >= window) {
      sum.status = MissionStatus::Stalled;
      sink.event(R"({"event":"oscillation","step":)" + std::to_string(step) + "}");
      break;
    }
  }
  sum.final_mean_distance = mean_distance<D>(pos, def.goal, &sum.final_max_distance);
  sink.event(std::string(R"({"event":"termination","status":")") + to_string(sum.status) +
             R"(","steps":)" + std::to_string(sum.steps) + "}");
  sink.finish(sum);
  return sum;
}

template double min_separation<2>(std::span<const Vec2>, double);
template double min_separation<3>(std::span<const Vec3>, double);
template MissionSummary run_mission<2>(const MissionDef<2>&, Environment<2>&, const GoalHeuristic<2>&,
                                       std::vector<Vec2>, const CertifyFn<2>&, MissionSink<2>&,
                                       const std::atomic<bool>*);
template MissionSummary run_mission<3>(const MissionDef<3>&, Environment<3>&, const GoalHeuristic<3>&,
                                       std::vector<Vec3>, const CertifyFn<3>&, MissionSink<3>&,
                                       const std::atomic<bool>*);

}  // namespace ripsnav
