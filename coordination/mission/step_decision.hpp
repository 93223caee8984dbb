// A step decided by robots (the decentralized runtime, in process or over DDS) turned into a
// StepPlan: the committed moves chained into execution order, and the plan's fields.
#pragma once
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "coordination/mission/step_plan.hpp"

namespace ripsnav {

// The push in execution order: the head, then whoever moves into the position it left, until the
// tail. nullopt while a robot of the chain has not committed (or the commits form no chain).
template <int D>
std::optional<std::vector<Move<D>>> push_chain(const std::map<int, Move<D>>& committed, int head,
                                               int tail) {
  if (head < 0) return std::nullopt;
  std::vector<Move<D>> moves;
  for (int at = head;;) {
    auto it = committed.find(at);
    if (it == committed.end()) return std::nullopt;
    moves.push_back(it->second);
    if (at == tail) return moves;
    int next = -1;
    for (const auto& [r, mv] : committed)
      if (mv.to == it->second.from) next = r;
    if (next < 0 || moves.size() > committed.size()) return std::nullopt;
    at = next;
  }
}

// A Moved plan: frontier kind from the key (kind index 0 fence, then degenerate-(d-2) .. 0), the
// simplex from its ids, the path tail .. head from the moves (head first).
template <int D>
void fill_moved_plan(StepPlan<D>& plan, const CandidateKey& key, const Vec<D>& f, int tail,
                     std::span<const int> viewers, bool bridge, std::vector<Move<D>> moves) {
  plan.status = PlanStatus::Moved;
  plan.kind = key.kind == 0                 ? FrontierKind::Fence
              : key.kind == D               ? FrontierKind::Passage
              : (D == 3 && key.kind == 1) ? FrontierKind::Degenerate1
                                          : FrontierKind::Degenerate0;
  plan.key = key;
  plan.frontier = f;
  plan.simplex.clear();
  for (const int v : key.simplex)
    if (v >= 0) plan.simplex.push_back(v);
  plan.tail = tail;
  plan.viewers.assign(viewers.begin(), viewers.end());
  plan.bridge = bridge;
  plan.path.clear();
  for (auto it = moves.rbegin(); it != moves.rend(); ++it) plan.path.push_back(it->robot);
  plan.moves = std::move(moves);
}

}  // namespace ripsnav
