#include "coordination/mission/mission_team.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "coordination/mission/run_folder.hpp"  // fmt_double
#include "geometry/predicates.hpp"

namespace ripsnav::detail {
namespace {

template <int D>
std::string json_point(const Vec<D>& p) {
  std::string s = "[";
  for (int d = 0; d < D; ++d) s += (d ? "," : "") + fmt_double(p[d]);
  return s + "]";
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

}  // namespace

template <int D>
EventEffects<D> EventRunner<D>::apply(int step) {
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

template <int D>
bool EventRunner<D>::fail(int step, const MissionEvent<D>& e, Rng& rng) {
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

template <int D>
const char* EventRunner<D>::refusal(const Vec<D>& p) const {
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

template <int D>
bool EventRunner<D>::insert(int step, const MissionEvent<D>& e, Rng& rng) {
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

template class EventRunner<2>;
template class EventRunner<3>;

}  // namespace ripsnav::detail
