// A priority queue for the network simulator: events come out in (time, seq) order, and no
// event is pushed earlier than the last one taken (simulated time never goes back). A radix
// heap on the bits of the time (non-negative doubles order like their bit patterns): push is
// O(1), pop amortized O(64); events of equal time leave in seq order, seq increasing with every
// push. Events pushed before the current earliest one (a timer's handler) wait in a small
// binary heap. Replaces a binary heap whose sift-down dominated large teams' steps.
#pragma once
#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "geometry/assert.hpp"

namespace ripsnav {

template <class E>  // E: double time (>= 0), std::uint64_t seq (increasing per push)
class MonotoneQueue {
 public:
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  // The earliest event (not empty).
  const E& top() {
    if (!early_.empty()) return early_.front();
    if (head_ == b_[0].size()) refill();
    return b_[0][head_];
  }
  void push(const E& e) {
    RIPSNAV_ASSERT(e.time >= 0, "event time before 0");
    const std::uint64_t k = key(e.time);
    ++size_;
    if (k < last_) {  // before the reference (a timer fired before the earliest event)
      early_.push_back(e);
      std::push_heap(early_.begin(), early_.end(), After{});
      return;
    }
    b_[bucket_of(k)].push_back(e);
  }
  void pop() {  // not empty
    top();
    --size_;
    if (!early_.empty()) {
      std::pop_heap(early_.begin(), early_.end(), After{});
      early_.pop_back();
      return;
    }
    ++head_;
  }

 private:
  struct After {
    bool operator()(const E& a, const E& b) const {
      return a.time > b.time || (a.time == b.time && a.seq > b.seq);
    }
  };
  static std::uint64_t key(double t) { return std::bit_cast<std::uint64_t>(t + 0.0); }
  std::size_t bucket_of(std::uint64_t k) const {
    return k == last_ ? 0 : static_cast<std::size_t>(64 - std::countl_zero(k ^ last_));
  }
  // Bucket 0 ran out: the lowest non-empty bucket holds the minimum, which becomes the
  // reference; that bucket's events move down.
  void refill() {
    b_[0].clear();
    head_ = 0;
    std::size_t i = 1;
    while (b_[i].empty()) ++i;
    std::vector<E>& src = b_[i];
    std::uint64_t lo = key(src[0].time);
    for (const E& e : src) lo = std::min(lo, key(e.time));
    last_ = lo;
    for (const E& e : src) b_[bucket_of(key(e.time))].push_back(e);
    src.clear();
    // Equal times may have come from several buckets: restore seq order once; later pushes of
    // this time append with larger seq.
    std::sort(b_[0].begin(), b_[0].end(), [](const E& a, const E& b) { return a.seq < b.seq; });
  }

  std::array<std::vector<E>, 65> b_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  std::uint64_t last_ = 0;  // the reference key: bucket 0 holds events of this key
  std::vector<E> early_;    // min-heap of the (rare) events pushed before the reference
};

}  // namespace ripsnav
