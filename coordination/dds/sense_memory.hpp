// What one robot of a DDS agent process remembers of its own obstacle sensing. The world answers
// a sensing query from the static obstacles and bounds alone (body fits, swept capsule clear,
// sight line clear), so the answer to the same query (kind and exact end points) never changes
// during a mission: a batch whose every asked query the robot has already had answered needs no
// round trip to the world. Queries skipped by the batch's if_prev rule are not asked, so not
// remembered. The memory belongs to one robot: it never answers from another robot's sensing.
#pragma once
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "coordination/decentralized/agent.hpp"
#include "geometry/rng.hpp"

namespace ripsnav {

template <int D>
class SenseMemory {
 public:
  // Bounds the memory: it starts over when it holds this many answers.
  static constexpr std::size_t kMaxAnswers = std::size_t{1} << 14;

  // The batch's answers from memory into out (skipped if_prev queries 0), or false when some
  // asked query is unknown (out is then unspecified).
  bool recall(std::span<const SenseQuery<D>> qs, std::vector<std::uint8_t>& out) const {
    out.assign(qs.size(), 0);
    for (std::size_t i = 0; i < qs.size(); ++i) {
      if (skipped(qs, out, i)) continue;
      const auto it = known_.find(key(qs[i]));
      if (it == known_.end()) return false;
      out[i] = it->second;
    }
    return true;
  }
  // Keeps the answers the world gave for the batch's asked queries.
  void remember(std::span<const SenseQuery<D>> qs, const std::vector<std::uint8_t>& out) {
    if (known_.size() + qs.size() > kMaxAnswers) known_.clear();
    for (std::size_t i = 0; i < qs.size(); ++i)
      if (!skipped(qs, out, i)) known_[key(qs[i])] = out[i];
  }
  std::size_t size() const { return known_.size(); }

 private:
  using Key = std::array<std::uint64_t, 1 + 2 * D>;
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 0;
      for (const std::uint64_t w : k) h = Rng::mix(h, w);
      return static_cast<std::size_t>(h);
    }
  };
  static bool skipped(std::span<const SenseQuery<D>> qs, const std::vector<std::uint8_t>& out,
                      std::size_t i) {
    return qs[i].if_prev && (i == 0 || out[i - 1] == 0);
  }
  // The kind and both points, bit for bit (-0.0 and 0.0 are different keys: only a miss).
  static Key key(const SenseQuery<D>& q) {
    Key k{};
    k[0] = static_cast<std::uint64_t>(q.kind);
    for (int d = 0; d < D; ++d) {
      k[static_cast<std::size_t>(1 + d)] = std::bit_cast<std::uint64_t>(q.a[d]);
      k[static_cast<std::size_t>(1 + D + d)] =
          std::bit_cast<std::uint64_t>(q.kind == SenseKind::BodyFits ? q.a[d] : q.b[d]);
    }
    return k;
  }
  std::unordered_map<Key, std::uint8_t, Hash> known_;
};

}  // namespace ripsnav
