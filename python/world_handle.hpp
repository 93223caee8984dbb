// ripsnav.World's C++ side: a loaded world (2D or 3D) and the environments that answer
// fits / clear / sees for a body radius, kept per radius (each holds an Embree scene).
#pragma once
#include <map>
#include <memory>
#include <variant>

#include "coordination/mission/world_env.hpp"
#include "maps/scenario.hpp"

namespace ripsnav::py_bind {

struct WorldHandle {
  explicit WorldHandle(std::shared_ptr<const ScenarioWorld> w) : world(std::move(w)) {}
  WorldHandle(const WorldHandle&) = delete;
  WorldHandle& operator=(const WorldHandle&) = delete;

  std::shared_ptr<const ScenarioWorld> world;
  std::map<double, std::unique_ptr<WorldEnvironment<2>>> env2;
  std::map<double, std::unique_ptr<WorldEnvironment<3>>> env3;

  int dim() const { return std::holds_alternative<World2>(world->world) ? 2 : 3; }
  template <int D>
  const WorldOf<D>& get() const { return std::get<WorldOf<D>>(world->world); }
  template <int D>
  WorldEnvironment<D>& env(double r) {
    auto& cache = [this]() -> auto& {
      if constexpr (D == 2) return env2; else return env3;
    }();
    auto it = cache.find(r);
    if (it == cache.end())
      it = cache.emplace(r, std::make_unique<WorldEnvironment<D>>(get<D>(), r, 1.0)).first;
    return *it->second;
  }
};

}  // namespace ripsnav::py_bind
