#include "coordination/mission/mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "geometry/point_grid.hpp"
#include "coordination/mission/run_folder.hpp"  // fmt_double
#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"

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
double min_separation(std::span<const Vec<D>> pos, double R, double probe) {
  // When the search within `probe` (default R / 4; the mission passes a little more than last
  // step's answer) finds a pair, no pair outside it can be closer, so only a team without one
  // pays for the search within R. sqrt is monotone and norm() is sqrt(squaredNorm()): the same
  // value as taking norms.
  PointGrid<D> idx;
  const double first = probe > 0 ? std::min(probe, R) : 0.25 * R;  // == R: one search
  for (const double s : {first, R}) {
    idx.build(pos, s);
    double best2 = std::numeric_limits<double>::infinity();
    const Vec<D> m = Vec<D>::Constant(s);
    for (std::size_t i = 0; i < pos.size(); ++i) {
      idx.for_each_in_box(pos[i] - m, pos[i] + m, [&](int j) {
        if (static_cast<std::size_t>(j) > i)
          best2 = std::min(best2, (pos[i] - pos[static_cast<std::size_t>(j)]).squaredNorm());
      });
    }
    const double best = std::sqrt(best2);
    if (best < s || s == R) return std::min(R, best);
  }
  return R;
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

// Every robot by id, and the planner's view: the active ones renumbered 0..n-1 in id order.
template <int D>
struct Team {
  std::vector<Vec<D>> pos;
  std::vector<RobotState> state;
  std::vector<std::uint8_t> active;  // the certificate's flags
  std::vector<int> ids;              // planner index -> robot id
  std::vector<Vec<D>> apos, failed;  // active positions (planner order), failed positions

  int num_active() const { return static_cast<int>(ids.size()); }
  void refresh() {
    ids.clear();
    apos.clear();
    failed.clear();
    for (std::size_t i = 0; i < pos.size(); ++i) {
      if (active[i]) {
        ids.push_back(static_cast<int>(i));
        apos.push_back(pos[i]);
      } else {
        failed.push_back(pos[i]);
      }
    }
  }
  void add(const Vec<D>& p) {
    pos.push_back(p);
    state.push_back(RobotState::Active);
    active.push_back(1);
    ids.push_back(static_cast<int>(pos.size()) - 1);
    apos.push_back(p);
  }
};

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
}

template <int D>
std::string json_point(const Vec<D>& p) {
  std::string s = "[";
  for (int d = 0; d < D; ++d) s += (d ? "," : "") + fmt_double(p[d]);
  return s + "]";
}

template <int D>
std::string text_point(const Vec<D>& p) {
  std::string s = "(";
  for (int d = 0; d < D; ++d) s += (d ? ", " : "") + fmt_double(p[d]);
  return s + ")";
}

std::string json_ids(const std::vector<int>& ids) {
  std::string s = "[";
  for (std::size_t i = 0; i < ids.size(); ++i) s += (i ? "," : "") + std::to_string(ids[i]);
  return s + "]";
}

// Uniform direction: rejection from the cube (no trigonometry, so bit-identical everywhere).
template <int D>
Vec<D> random_direction(Rng& rng) {
  while (true) {
    Vec<D> u;
    for (int d = 0; d < D; ++d) u[d] = rng.uniform(-1.0, 1.0);
    const double n2 = u.squaredNorm();
    if (n2 > 1e-6 && n2 <= 1.0) return u / std::sqrt(n2);
  }
}

template <int D>
struct EventEffects {
  bool team = false;    // robots failed or joined
  bool failed = false;  // robots failed
  bool goal = false;    // the goal moved (to new_goal)
  Vec<D> new_goal = Vec<D>::Zero();
};

// Applies the scenario events of one step to the team, reporting each to the sink.
template <int D>
class EventRunner {
 public:
  EventRunner(const MissionDef<D>& def, Environment<D>& env, Team<D>& team, MissionSink<D>& sink)
      : def_(def), env_(env), team_(team), sink_(sink) {}

  EventEffects<D> apply(int step) {
    EventEffects<D> out;
    for (std::size_t k = 0; k < def_.events.size(); ++k) {
      const MissionEvent<D>& e = def_.events[k];
      if (e.step != step) continue;
      Rng rng(Rng::mix(Rng::mix(def_.event_seed, static_cast<std::uint64_t>(step)), k));
      switch (e.kind) {
        case MissionEventKind::Fail:
          if (fail(step, e, rng)) out.team = out.failed = true;
          break;
        case MissionEventKind::Insert:
          if (insert(step, e, rng)) out.team = true;
          break;
        case MissionEventKind::Goal:
          out.goal = true;
          out.new_goal = e.goal;
          sink_.event(R"({"event":"goal","step":)" + std::to_string(step) + R"(,"position":)" +
                      json_point<D>(e.goal) + "}");
          break;
      }
    }
    return out;
  }

 private:
  bool fail(int step, const MissionEvent<D>& e, Rng& rng) {
    std::vector<int> hit, ignored;
    if (!e.robots.empty()) {
      for (const int id : e.robots) {
        const bool ok = id >= 0 && static_cast<std::size_t>(id) < team_.pos.size() &&
                        team_.active[static_cast<std::size_t>(id)];
        (ok ? hit : ignored).push_back(id);
      }
    } else {
      // Partial Fisher-Yates over the active ids: `count` distinct robots.
      std::vector<int> pool = team_.ids;
      const std::size_t k = std::min(pool.size(), static_cast<std::size_t>(e.count));
      for (std::size_t t = 0; t < k; ++t) std::swap(pool[t], pool[t + rng.below(pool.size() - t)]);
      hit.assign(pool.begin(), pool.begin() + static_cast<std::ptrdiff_t>(k));
      if (k < static_cast<std::size_t>(e.count))
        sink_.warning("step " + std::to_string(step) + ": fail count " + std::to_string(e.count) +
                      " but only " + std::to_string(k) + " robots are active");
    }
    std::sort(hit.begin(), hit.end());
    for (const int id : hit) {
      team_.active[static_cast<std::size_t>(id)] = 0;
      team_.state[static_cast<std::size_t>(id)] = RobotState::Failed;
    }
    std::string j =
        R"({"event":"fail","step":)" + std::to_string(step) + R"(,"robots":)" + json_ids(hit);
    if (!ignored.empty()) {
      j += R"(,"ignored":)" + json_ids(ignored);
      std::string ids;
      for (const int id : ignored) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
      sink_.warning("step " + std::to_string(step) + ": fail: robot id(s) " + ids +
                    " name no active robot; ignored");
    }
    sink_.event(j + "}");
    team_.refresh();  // later events of this step pick from the robots still active
    return !hit.empty();
  }

  // Why a new body at p would break the configuration (nullptr: it may join). It must fit (in
  // bounds, >= r from obstacles), keep 2r from every body, see an active robot within R (so the
  // communication and sensing graphs stay connected), and touch no line between two active
  // robots within R (so no sensing edge is lost). Every test is exact.
  const char* refusal(const Vec<D>& p) const {
    const double R = def_.planner.R, r = def_.robot.radius;
    if (!env_.body_fits(p)) return "obstacle_or_bounds";
    if (bodies_.any_closer_than(p, 2 * r)) return "body_overlap";
    const auto& pos = team_.pos;
    const auto on = [&](int i) { return team_.active[static_cast<std::size_t>(i)] != 0; };
    bool near = false, seen = false;
    const Vec<D> mR = Vec<D>::Constant(R);
    bodies_.for_each_in_box(p - mR, p + mR, [&](int q) {
      if (seen || !on(q) || compare_distance<D>(p, pos[q], R) == Sign::Positive) return;
      near = true;
      seen = env_.sight_clear(p, pos[q]) && !bodies_.segment_near_body(p, pos[q], r, false, q, -1);
    });
    if (!near) return "out_of_range";
    if (!seen) return "not_visible";
    // A segment of length <= R within r of p has an endpoint within R/2 + r of p.
    bool cuts = false;
    const Vec<D> mh = Vec<D>::Constant(0.5 * R + r);
    bodies_.for_each_in_box(p - mh, p + mh, [&](int i) {
      if (cuts || !on(i)) return;
      bodies_.for_each_in_box(pos[i] - mR, pos[i] + mR, [&](int j) {
        if (cuts || j == i || !on(j) || compare_distance<D>(pos[i], pos[j], R) == Sign::Positive)
          return;
        cuts = compare_point_segment_distance<D>(p, pos[i], pos[j], r) != Sign::Positive;
      });
    });
    return cuts ? "cuts_sensing_edge" : nullptr;
  }

  bool insert(int step, const MissionEvent<D>& e, Rng& rng) {
    const std::string at = std::to_string(step);
    bodies_.build(team_.pos, def_.planner.R);
    std::vector<int> added;
    const auto join = [&](const Vec<D>& p) {
      team_.add(p);
      added.push_back(static_cast<int>(team_.pos.size()) - 1);
      bodies_.build(team_.pos, def_.planner.R);  // pos may have moved in memory
    };
    if (!e.positions.empty()) {
      for (const Vec<D>& p : e.positions) {
        if (const char* why = refusal(p)) {
          sink_.event(R"({"event":"insert_refused","step":)" + at + R"(,"position":)" +
                      json_point<D>(p) + R"(,"reason":")" + why + "\"}");
          sink_.warning("step " + at + ": insert at " + text_point<D>(p) + " refused: " + why);
        } else {
          join(p);
        }
      }
    } else {
      // Candidates at R - delta around random active robots: the first that fit join.
      const double dist = def_.planner.R - def_.planner.delta;
      for (int a = 0; !team_.ids.empty() && a < def_.insert_attempts * e.count &&
                      static_cast<int>(added.size()) < e.count;
           ++a) {
        const int q = team_.ids[static_cast<std::size_t>(rng.below(team_.ids.size()))];
        const Vec<D> p = team_.pos[static_cast<std::size_t>(q)] + dist * random_direction<D>(rng);
        if (!refusal(p)) join(p);
      }
      const int missing = e.count - static_cast<int>(added.size());
      if (missing > 0) {
        sink_.event(R"({"event":"insert_refused","step":)" + at + R"(,"count":)" +
                    std::to_string(missing) + R"(,"reason":"no_room"})");
        sink_.warning("step " + at + ": placed " + std::to_string(added.size()) + " of " +
                      std::to_string(e.count) + " inserted robots (no room next to the team)");
      }
    }
    if (added.empty()) return false;
    std::string pts = "[";
    for (std::size_t i = 0; i < added.size(); ++i)
      pts += (i ? "," : "") + json_point<D>(team_.pos[static_cast<std::size_t>(added[i])]);
    sink_.event(R"({"event":"insert","step":)" + at + R"(,"robots":)" + json_ids(added) +
                R"(,"positions":)" + pts + "]}");
    return true;
  }

  const MissionDef<D>& def_;
  Environment<D>& env_;
  Team<D>& team_;
  MissionSink<D>& sink_;
  PointGrid<D> bodies_;  // every body (insert checks)
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

template <int D>
MissionSummary run_mission(const MissionDef<D>& def, Environment<D>& env, const GoalHeuristic<D>& h,
                           std::vector<Vec<D>> pos, const CertifyFn<D>& certify,
                           MissionSink<D>& sink, const std::atomic<bool>* interrupt,
                           const HeuristicFn<D>& heuristic_for) {
  MissionSummary sum;
  const double R = def.planner.R;
  Team<D> team;
  team.pos = std::move(pos);
  team.state.assign(team.pos.size(), RobotState::Active);
  team.active.assign(team.pos.size(), 1);
  team.refresh();
  TeamEnvironment<D> tenv(env, def.robot.radius, R);
  Vec<D> goal = def.goal;
  std::unique_ptr<GoalHeuristic<D>> owned_h;  // the heuristic of a moved goal
  const GoalHeuristic<D>* hc = &h;
  std::unique_ptr<StepPlanner<D>> planner;
  double msg_per_robot_sum = 0;
  int msg_steps = 0;
  EventRunner<D> events(def, env, team, sink);
  std::uint64_t h_changes = 0;  // goal events so far (a new heuristic each)

  sink.event(R"({"event":"start","robots":)" + std::to_string(team.pos.size()) + "}");
  const auto apply = [&](int step) {
    const EventEffects<D> eff = events.apply(step);
    if (eff.goal) {
      RIPSNAV_ASSERT(static_cast<bool>(heuristic_for), "goal events need heuristic_for");
      goal = eff.new_goal;
      owned_h = heuristic_for(goal);
      hc = owned_h.get();
      ++h_changes;
      if (planner) planner->set_heuristic(hc);
    }
    if (eff.team) {
      team.refresh();
      tenv.set_failed(team.failed);
      planner.reset();  // a fresh planner: its incremental state assumes the same robots
    }
    return eff;
  };
  const EventEffects<D> first = apply(0);  // step-0 events shape the initial configuration
  sink.begin(team.pos, team.state);
  sum.min_separation = min_separation<D>(team.pos, R);
  double last_separation = sum.min_separation;
  sum.min_clearance = min_clearance<D>(team.pos, env);
  double best_team = std::numeric_limits<double>::infinity();
  int best_step = 0;
  bool corridor = false;
  std::vector<Vec<D>> before;
  const std::vector<Move<D>> no_moves;
  sum.status = MissionStatus::MaxSteps;

  PositionMemo<D> clearance_of, h_of;
  const auto fill_stats = [&](StepStats& st) {
    st.min_separation = min_separation<D>(team.pos, R, 1.25 * last_separation);
    last_separation = st.min_separation;
    st.min_clearance = std::numeric_limits<double>::infinity();
    for (const double c : clearance_of.values(team.pos, 1, [&](const Vec<D>& p) { return env.clearance(p); }))
      st.min_clearance = std::min(st.min_clearance, c);
    st.active = team.num_active();
    st.near_goal = count_within<D>(team.apos, goal, def.goal_radius);
    sum.min_separation = std::min(sum.min_separation, st.min_separation);
    sum.min_clearance = std::min(sum.min_clearance, st.min_clearance);
  };
  // The certificate's verdict on a step (clean when certification is off).
  const auto certified = [&](int step, std::span<const Vec<D>> b, std::span<const Move<D>> moves,
                             StepStats& st, const TeamFlags& flags) {
    CertifyResult<D> cr;
    if (def.certify && certify) {
      const auto tc = std::chrono::steady_clock::now();
      cr = certify(step, b, moves, team.pos, flags);
      st.certify_ms = ms_since(tc);
      sum.certify_ms_total += st.certify_ms;
    }
    return cr;
  };
  const auto report_violation = [&](int step, const CertifyResult<D>& cr,
                                    std::span<const Vec<D>> b) {
    ++sum.violations;
    sink.violation(step, cr, b, team.pos);
    sink.event(R"({"event":"violation","step":)" + std::to_string(step) + R"(,"kind":")" + cr.kind +
               "\"}");
    sum.status = MissionStatus::Violation;
  };
  // A step where events changed the team and the mission ends before anything moves: recorded
  // (no moves) so the trajectory shows the change, and certified with `flags`.
  const auto still_step = [&](int step, const TeamFlags& flags) {
    StepStats st;
    st.step = step;
    fill_stats(st);
    const CertifyResult<D> cr = certified(step, team.pos, no_moves, st, flags);
    sink.step(StepPlan<D>{}, st, team.pos, team.state);
    sum.steps = step;
    if (!cr.ok) report_violation(step, cr, team.pos);
  };
  // After failures: no active robot left (stalled) or a split sensing graph (partitioned) ends
  // the mission; when partitioned, `groups` holds the components for the certificate.
  std::vector<int> groups;
  const auto ends_after_failure = [&](int step) {
    if (team.ids.empty()) {
      sink.event(R"({"event":"no_active_robots","step":)" + std::to_string(step) + "}");
      sum.status = MissionStatus::Stalled;
      return true;
    }
    groups = sensing_components<D>(team.pos, team.active, R, env);
    const int c = 1 + *std::max_element(groups.begin(), groups.end());
    if (c == 1) {
      groups.clear();
      return false;
    }
    sink.event(R"({"event":"partitioned","step":)" + std::to_string(step) + R"(,"components":)" +
               std::to_string(c) + "}");
    sum.status = MissionStatus::Partitioned;
    return true;
  };

  bool over = false;
  if (first.failed && ends_after_failure(0)) {
    // Step 0 was recorded by begin(); certify it with the declared groups.
    StepStats st;
    const CertifyResult<D> cr = certified(0, team.pos, no_moves, st, {team.active, groups});
    if (!cr.ok) report_violation(0, cr, team.pos);
    over = true;
  }
  for (int step = 1; step <= def.max_steps && !over; ++step) {
    if (interrupt && interrupt->load()) {
      sum.status = MissionStatus::Interrupted;
      break;
    }
    const EventEffects<D> eff = apply(step);
    if (eff.failed && ends_after_failure(step)) {
      still_step(step, {team.active, groups});
      break;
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
    const auto t0 = std::chrono::steady_clock::now();
    StepPlan<D> plan = planner->plan(team.apos);
    StepStats st;
    st.step = step;
    st.compute_ms = ms_since(t0);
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
      const double mean = mean_distance<D>(team.apos, goal);
      bool any_in = false;
      for (const auto& p : team.apos) any_in = any_in || (p - goal).norm() <= def.goal_radius;
      sum.status = mean <= def.goal_radius ? MissionStatus::Reached
                   : any_in               ? MissionStatus::Rendezvous
                                          : MissionStatus::Stalled;
      sink.event(R"({"event":"fixed_point","step":)" + std::to_string(step) + "}");
      if (eff.team) still_step(step, {team.active, {}});
      break;
    }
    const bool deg = plan.kind != FrontierKind::Fence;
    if (plan.status == PlanStatus::Moved && deg != corridor) {
      corridor = deg;
      sink.event(std::string(R"({"event":")") + (deg ? "corridor_entered" : "corridor_left") +
                 R"(","step":)" + std::to_string(step) + R"(,"kind":")" + to_string(plan.kind) + "\"}");
    }
    if (plan.bridge)
      sink.event(R"({"event":"bridge","step":)" + std::to_string(step) + "}");
    before = team.pos;
    for (const Move<D>& mv : plan.moves) {
      team.apos[static_cast<std::size_t>(mv.robot)] = mv.to;
      team.pos[static_cast<std::size_t>(team.ids[static_cast<std::size_t>(mv.robot)])] = mv.to;
      st.duration_s += (mv.to - mv.from).norm() / def.robot.max_speed;
    }
    to_robot_ids<D>(plan, team.ids);
    sum.makespan_s += st.duration_s;
    sum.steps = step;
    fill_stats(st);
    const CertifyResult<D> cr = certified(step, before, plan.moves, st, {team.active, {}});
    sink.step(plan, st, team.pos, team.state);
    if (!cr.ok) {
      report_violation(step, cr, before);
      break;
    }
    if (def.stop_when_gathered && st.near_goal == st.active) {
      sum.status = MissionStatus::Reached;
      sink.event(R"({"event":"gathered","step":)" + std::to_string(step) + "}");
      break;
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
      break;
    }
  }
  sum.robots = static_cast<int>(team.pos.size());
  sum.goal.assign(goal.data(), goal.data() + D);
  sum.final_mean_distance =
      mean_distance<D>(team.apos.empty() ? team.pos : team.apos, goal, &sum.final_max_distance);
  sink.event(std::string(R"({"event":"termination","status":")") + to_string(sum.status) +
             R"(","steps":)" + std::to_string(sum.steps) + "}");
  sink.finish(sum);
  return sum;
}

template <int D>
TeamEnvironment<D>::TeamEnvironment(Environment<D>& world, double robot_radius, double R)
    : world_(world), r_(robot_radius), R_(R) {}

template <int D>
void TeamEnvironment<D>::set_failed(std::span<const Vec<D>> failed) {
  failed_.assign(failed.begin(), failed.end());
  grid_.build(failed_, R_);
}

template <int D>
bool TeamEnvironment<D>::body_fits(const Vec<D>& p) const {
  return world_.body_fits(p) && (failed_.empty() || !grid_.any_closer_than(p, 2 * r_));
}

template <int D>
bool TeamEnvironment<D>::swept_clear(const Vec<D>& a, const Vec<D>& b) const {
  return world_.swept_clear(a, b) &&
         (failed_.empty() || !grid_.segment_near_body(a, b, 2 * r_, true, -1, -1));
}

template <int D>
bool TeamEnvironment<D>::sight_clear(const Vec<D>& a, const Vec<D>& b) const {
  return world_.sight_clear(a, b) &&
         (failed_.empty() || !grid_.segment_near_body(a, b, r_, false, -1, -1));
}

template <int D>
void TeamEnvironment<D>::sensing(std::span<const Vec<D>> pos,
                                 std::span<const std::array<int, 2>> edges,
                                 std::vector<std::uint8_t>& los) {
  if (failed_.empty()) return world_.sensing(pos, edges, los);
  // Edges name the first pos.size() bodies; the failed ones only occlude.
  all_.assign(pos.begin(), pos.end());
  all_.insert(all_.end(), failed_.begin(), failed_.end());
  world_.sensing(all_, edges, los);
}

template <int D>
std::vector<int> sensing_components(std::span<const Vec<D>> pos,
                                    std::span<const std::uint8_t> active, double R,
                                    Environment<D>& env) {
  const int n = static_cast<int>(pos.size());
  const auto on = [&](int i) { return active.empty() || active[static_cast<std::size_t>(i)] != 0; };
  PointGrid<D> grid;
  grid.build(pos, R);
  std::vector<std::array<int, 2>> edges;
  const Vec<D> m = Vec<D>::Constant(R);
  for (int i = 0; i < n; ++i) {
    if (!on(i)) continue;
    grid.for_each_in_box(pos[i] - m, pos[i] + m, [&](int j) {
      if (j > i && on(j) && compare_distance<D>(pos[i], pos[j], R) != Sign::Positive)
        edges.push_back({i, j});
    });
  }
  std::sort(edges.begin(), edges.end());
  std::vector<std::uint8_t> los;
  env.sensing(pos, edges, los);
  std::vector<int> parent(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) parent[static_cast<std::size_t>(i)] = i;
  const auto find = [&](int v) {
    while (parent[static_cast<std::size_t>(v)] != v) v = parent[static_cast<std::size_t>(v)];
    return v;
  };
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (!los[e]) continue;
    const int a = find(edges[e][0]), b = find(edges[e][1]);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  std::vector<int> label(static_cast<std::size_t>(n), -1), of_root(static_cast<std::size_t>(n), -1);
  int next = 0;
  for (int i = 0; i < n; ++i) {
    if (!on(i)) continue;
    int& l = of_root[static_cast<std::size_t>(find(i))];
    if (l < 0) l = next++;
    label[static_cast<std::size_t>(i)] = l;
  }
  return label;
}

template class TeamEnvironment<2>;
template class TeamEnvironment<3>;
template std::vector<int> sensing_components<2>(std::span<const Vec2>,
                                                std::span<const std::uint8_t>, double,
                                                Environment<2>&);
template std::vector<int> sensing_components<3>(std::span<const Vec3>,
                                                std::span<const std::uint8_t>, double,
                                                Environment<3>&);
template double min_separation<2>(std::span<const Vec2>, double, double);
template double min_separation<3>(std::span<const Vec3>, double, double);
template MissionSummary run_mission<2>(const MissionDef<2>&, Environment<2>&,
                                       const GoalHeuristic<2>&, std::vector<Vec2>,
                                       const CertifyFn<2>&, MissionSink<2>&,
                                       const std::atomic<bool>*, const HeuristicFn<2>&);
template MissionSummary run_mission<3>(const MissionDef<3>&, Environment<3>&,
                                       const GoalHeuristic<3>&, std::vector<Vec3>,
                                       const CertifyFn<3>&, MissionSink<3>&,
                                       const std::atomic<bool>*, const HeuristicFn<3>&);

}  // namespace ripsnav
