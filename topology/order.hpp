// The one total order used for every choice among candidates (frontier node, degenerate candidate,
// tail, parent). Lattices make equal keys common, so every field below breaks ties in turn:
//   (key ascending, kind ascending, simplex ids lexicographic, side, sample index).
// `kind` is the fence dimension order: fence candidates (kind 0) before degenerate-(d-2) ... before
// degenerate-0 before passage; the planner only compares candidates of one kind at a time, but the order is total.
#pragma once
#include <array>
#include <compare>
#include <cstdint>

namespace ripsnav {

struct CandidateKey {
  double key = 0.0;                 // heuristic distance to the goal (smaller is better)
  std::int8_t kind = 0;             // 0 = fence; 1 + (d-2-k) for degenerate-k; d for passage
  std::array<int, 3> simplex{-1, -1, -1};  // vertex ids ascending, unused slots -1
  std::int8_t side = 0;             // Side as int for fences (-1/+1), 0 for degenerate
  int sample = 0;                   // degenerate sampling index, 0 for fences

  // weak_ordering: keys are never NaN, and -0.0 == 0.0 as for operator==.
  friend std::weak_ordering operator<=>(const CandidateKey& a, const CandidateKey& b) {
    if (a.key < b.key) return std::weak_ordering::less;
    if (b.key < a.key) return std::weak_ordering::greater;
    if (auto c = a.kind <=> b.kind; c != 0) return c;
    if (auto c = a.simplex <=> b.simplex; c != 0) return c;
    if (auto c = a.side <=> b.side; c != 0) return c;
    return a.sample <=> b.sample;
  }
  friend bool operator==(const CandidateKey&, const CandidateKey&) = default;
};

}  // namespace ripsnav
