// The production Environment: a loaded world, robot bodies of radius r, and the Embree sensing
// scene. Every decision is one of geometry/'s exact tests; only clearance() (reporting) is inexact.
#pragma once
#include "coordination/mission/environment.hpp"
#include "geometry/clearance.hpp"
#include "geometry/sensing.hpp"

namespace ripsnav {

template <int D>
class WorldEnvironment final : public Environment<D> {
 public:
  // `world` must outlive this object.
  WorldEnvironment(const WorldOf<D>& world, double robot_radius, double R);
  bool body_fits(const Vec<D>& p) const override;
  bool swept_clear(const Vec<D>& a, const Vec<D>& b) const override;
  bool sight_clear(const Vec<D>& a, const Vec<D>& b) const override;
  void sensing(std::span<const Vec<D>> pos, std::span<const std::array<int, 2>> edges,
               std::vector<std::uint8_t>& los) override;
  // Distance to the nearest obstacle or bounds face, capped at 2R.
  double clearance(const Vec<D>& p) const override;
  Vec<D> bounds_min() const override { return world_.bounds().min; }
  Vec<D> bounds_max() const override { return world_.bounds().max; }
  const WorldOf<D>& world() const { return world_; }

 private:
  const WorldOf<D>& world_;
  double r_;
  double R_;
  SensingScene<D> scene_;
};

}  // namespace ripsnav
