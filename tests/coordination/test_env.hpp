// Test double for the planner's Environment: an obstacle-free box. Decisions are exact for the
// small, exactly representable coordinates the tests use; sensing blocks a pair when another body
// touches the segment (distance <= r), like the production sensing.
#pragma once
#include <algorithm>

#include "geometry/point_grid.hpp"
#include "coordination/mission/environment.hpp"

namespace ripsnav::test {

template <int D>
class FreeBox final : public Environment<D> {
 public:
  FreeBox(double half, double r) : lo_(Vec<D>::Constant(-half)), hi_(Vec<D>::Constant(half)), r_(r) {}
  bool body_fits(const Vec<D>& p) const override {
    for (int d = 0; d < D; ++d)
      if (p[d] - lo_[d] < r_ || hi_[d] - p[d] < r_) return false;
    return true;
  }
  bool swept_clear(const Vec<D>& a, const Vec<D>& b) const override {
    return body_fits(a) && body_fits(b);  // a box is convex
  }
  bool sight_clear(const Vec<D>&, const Vec<D>&) const override { return true; }
  void sensing(std::span<const Vec<D>> pos, std::span<const std::array<int, 2>> edges,
               std::vector<std::uint8_t>& los) override {
    PointGrid<D> idx;
    idx.build(pos, 4 * r_);
    los.resize(edges.size());
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const auto [i, j] = edges[e];
      los[e] = !idx.segment_near_body(pos[i], pos[j], r_, false, i, j);
    }
  }
  double clearance(const Vec<D>& p) const override {
    double c = 1e300;
    for (int d = 0; d < D; ++d) c = std::min({c, p[d] - lo_[d], hi_[d] - p[d]});
    return c;
  }
  Vec<D> bounds_min() const override { return lo_; }
  Vec<D> bounds_max() const override { return hi_; }

 private:
  Vec<D> lo_, hi_;
  double r_;
};

}  // namespace ripsnav::test
