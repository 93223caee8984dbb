// Builds the Scene of one frame from a run folder's data (the mjv_updateScene half of the split;
// gl_renderer.hpp is the mjr_render half). Frame k shows trajectory step k and, when steps.csv has
// row k+1, the plan that moves next: every push's frontier node, tail -> head path and fence, and
// the moves. A sampled frame (timeline.hpp) draws the same plan with the team in mid-motion.
//
// What is recomputed for display (the planner's objects are never touched):
//  * the Rips complex of the active robots with radius R (topology/rips.hpp) and its fences
//    (topology/fences.hpp, with the run's delta); failed robots take no part;
//  * sensing edges: communication edges whose segment touches no obstacle and passes farther than
//    the body radius r from every other robot centre (failed ones included), decided with the exact
//    predicates. This approximates the planner's ray-cast sensing graph; both ends are assumed to
//    be in free space, as the planner guarantees.
// Roles: tail = first robot of a push's path, head = its last, on path = the others; across
// pushes tail beats head beats on path; failed overrides everything, idle = the rest.
#pragma once
#include <cstddef>

#include "render/run_reader.hpp"
#include "render/scene.hpp"
#include "render/timeline.hpp"

namespace ripsnav::render {

struct SceneDef {
  bool edges = true;        // communication edges (drawn lighter where line of sight is blocked)
  bool sensing = true;      // distinguish sensing edges from communication-only edges
  bool simplices = true;    // 2-simplices (2D) as translucent triangles
  bool tetrahedra = false;  // 3D: faces of the tetrahedra (many; off by default)
  bool fences = true;
  bool path = true;  // roles, frontier node, move arrows
  bool goal = true;
  bool text = true;
  bool grid = false;  // ground grid under 3D views
  Palette palette;
  float edge_px = 1.0f;
  float sensing_px = 1.4f;
  float fence_px = 2.5f;
};

// `frame` indexes run.frames.
Scene build_scene(const RunData& run, std::size_t frame, const SceneDef& def = {});
// The frame at a time of the schedule; with at.clock_s the overlay also shows that time.
Scene build_scene(const RunData& run, const FrameTime& at, const SceneDef& def = {});

// Role of every robot in the frame (exposed for tests).
std::vector<RobotRole> robot_roles(const RunData& run, std::size_t frame);

}  // namespace ripsnav::render
