// Seeded initial placement: random, non-overlapping bodies near `start`, connected in both the
// communication and the sensing graph.
//
// Robots are drawn uniformly in a disc (ball in 3D) around start whose size makes the mean number
// of neighbours within R about `density` (radius R*sqrt(N/density) in 2D, R*(N/density)^(1/3) in
// 3D; edge effects make the measured mean somewhat lower). A draw is accepted when the body fits,
// keeps >= 2r from every placed body, and sees (obstacles and bodies) at least one placed robot
// within R. After N robots the whole sensing graph is checked; a failed attempt restarts with a
// derived seed, and after max_attempts placement gives up with a clear error.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "coordination/mission/defs.hpp"
#include "coordination/mission/environment.hpp"

namespace ripsnav {

struct PlacementDef {
  int count = 35;
  double density = 8.0;  // target mean number of neighbours within R
  std::uint64_t seed = 1;
  int max_attempts = 50;
};

struct PlacementError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <int D>
std::vector<Vec<D>> place_robots(const PlacementDef& def, const Vec<D>& start, double R,
                                 const RobotDef& robot, Environment<D>& env);

// True when both the communication graph and the sensing graph of pos are connected.
template <int D>
bool team_connected(std::span<const Vec<D>> pos, double R, Environment<D>& env);

}  // namespace ripsnav
