// The mission's team (every robot by id, and the planner's view of the active ones) and the
// scenario events that change it. Private to the mission runner (mission_run.cpp).
#pragma once
#include <cstdint>
#include <vector>

#include "coordination/mission/mission.hpp"
#include "geometry/point_grid.hpp"
#include "geometry/rng.hpp"

namespace ripsnav::detail {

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
  EventEffects<D> apply(int step);

 private:
  bool fail(int step, const MissionEvent<D>& e, Rng& rng);
  // Why a new body at p would break the configuration (nullptr: it may join). It must fit (in
  // bounds, >= r from obstacles), keep 2r from every body, see an active robot within R (so the
  // communication and sensing graphs stay connected), and touch no line between two active
  // robots within R (so no sensing edge is lost). Every test is exact.
  const char* refusal(const Vec<D>& p) const;
  bool insert(int step, const MissionEvent<D>& e, Rng& rng);

  const MissionDef<D>& def_;
  Environment<D>& env_;
  Team<D>& team_;
  MissionSink<D>& sink_;
  PointGrid<D> bodies_;  // every body (insert checks)
};

}  // namespace ripsnav::detail
