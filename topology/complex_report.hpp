// The content of `ripsnav complex` and of the bindings' ripsnav.complex(): the Rips d-skeleton of
// a point set, its fences with their virtual nodes, with a goal the frontier (the virtual node
// nearest the goal under the CandidateKey order), and with a world the sensing edges (line of
// sight, robot bodies of radius r occluding, geometry/sensing.hpp).
#pragma once
#include <array>
#include <optional>
#include <span>
#include <vector>

#include "geometry/sensing.hpp"
#include "geometry/world.hpp"
#include "topology/rips.hpp"

namespace ripsnav {

template <int D>
struct ComplexReport {
  int vertices = 0;
  std::vector<std::array<int, 2>> edges;  // = the communication edges (pairs within R)
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::array<int, 4>> tetrahedra;  // 3D only
  struct FenceNodes {
    std::array<int, D> simplex;
    std::vector<Vec<D>> nodes;  // the existing virtual nodes, positive side first
  };
  std::vector<FenceNodes> fences;
  struct Frontier {
    std::array<int, D> simplex;
    Vec<D> node;
  };
  std::optional<Frontier> frontier;  // with a goal, when some virtual node exists
  std::vector<Edge> sensing_edges;   // with a world, sorted
};

// `world` (may be null) must hold every point in its free space (the caller checks).
template <int D>
ComplexReport<D> complex_report(std::span<const Vec<D>> pts, double R, double delta,
                                const std::optional<Vec<D>>& goal, const WorldOf<D>* world = nullptr,
                                double body_radius = 0.0);

}  // namespace ripsnav
