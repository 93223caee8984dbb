// A hand-built run folder with a timed schedule, shared by the render library and CLI tests.
#pragma once
#include <filesystem>
#include <fstream>
#include <string>

namespace ripsnav::render::testing {

namespace detail {
inline void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}
}  // namespace detail

// A hand-built run folder with one step of 3 s in an empty 20 x 20 world: robot 0 moves from
// (2,2) to (4,2) during [0,2] s (the head, order 0), robot 1 from (2,6) to (2,10) during [1,3] s
// (the tail, order 1), robot 2 stands at (5,4).
inline void write_timed_run(const std::filesystem::path& run) {
  std::filesystem::create_directories(run);
  detail::write(run / "world.json",
                R"({"schema": 1, "dim": 2, "bounds": {"min": [0, 0], "max": [20, 20]}, )"
                R"("obstacles": []})"
                "\n");
  detail::write(run / "summary.json",
                R"({"schema": 1, "status": "reached", "steps": 1, "robots": 3, "dim": 2, )"
                R"("mode": "centralized", "radius": 6, "robot_radius": 0.5, "delta": 0.5, )"
                R"("goal": [18, 18], "goal_radius": 1})"
                "\n");
  detail::write(run / "trajectory.csv",
                "step,robot,x,y,state\n0,0,2,2,active\n0,1,2,6,active\n0,2,5,4,active\n"
                "1,0,4,2,active\n1,1,2,10,active\n1,2,5,4,active\n");
  detail::write(run / "steps.csv",
                "step,frontier_kind,frontier_x,frontier_y,tail,path_length,moved,pushes,duration_s,"
                "compute_ms,certify_ms,comm_components,sensing_components,min_separation,"
                "min_clearance,fence,viewers,path\n"
                "1,fence,4,2,1,2,2,1,3,0.1,0.1,1,1,3,1,0;2,0,1;0\n");
  detail::write(
      run / "pushes.csv",
      "step,push,frontier_kind,frontier_x,frontier_y,tail,path_length,fence,viewers,path\n"
      "1,0,fence,4,2,1,2,0;2,0,1;0\n");
  detail::write(run / "paths.csv",
                "step,push,order,robot,from_x,from_y,to_x,to_y,t_start,t_end\n"
                "1,0,0,0,2,2,4,2,0,2\n1,0,1,1,2,6,2,10,1,3\n");
}

}  // namespace ripsnav::render::testing
