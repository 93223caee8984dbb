// What the planner may ask of the world (obstacles and bounds). Robot-body questions are answered
// inside coordination/ from positions; this interface covers obstacles only, plus the sensing
// graph (which needs the ray caster because robot bodies and obstacles occlude).
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/types.hpp"

namespace ripsnav {

template <int D>
class Environment {
 public:
  virtual ~Environment() = default;
  // A body of radius r at p lies inside the bounds and keeps >= r from every obstacle.
  virtual bool body_fits(const Vec<D>& p) const = 0;
  // A body of radius r moving along a->b keeps >= r from every obstacle and stays in bounds.
  virtual bool swept_clear(const Vec<D>& a, const Vec<D>& b) const = 0;
  // The segment a-b touches no obstacle (sight line, no body margin).
  virtual bool sight_clear(const Vec<D>& a, const Vec<D>& b) const = 0;
  // For every communication edge, whether the two robots see each other: no obstacle and no other
  // robot body on the segment. `pos` are all bodies. los is resized to edges.size().
  virtual void sensing(std::span<const Vec<D>> pos, std::span<const std::array<int, 2>> edges,
                       std::vector<std::uint8_t>& los) = 0;
  // Distance from p to the nearest obstacle or bounds face, for reporting only (inexact).
  virtual double clearance(const Vec<D>& p) const = 0;
  virtual Vec<D> bounds_min() const = 0;
  virtual Vec<D> bounds_max() const = 0;
};

}  // namespace ripsnav
