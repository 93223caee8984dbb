#include "coordination/mission/run_folder.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "geometry/assert.hpp"
#include "maps/input_error.hpp"

namespace ripsnav {

std::string format_double(double v) {
  RIPSNAV_ASSERT(std::isfinite(v), "JSON has no representation for nan/inf");
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  RIPSNAV_ASSERT(res.ec == std::errc{}, "to_chars buffer too small");
  std::string s(buf, res.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string fmt_double(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

namespace {

std::FILE* open_or_throw(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw InputError(path, 0, 0, std::string("cannot create file: ") + std::strerror(errno));
  return f;
}

std::string join_ids(const std::vector<int>& ids) {
  std::string s;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (i) s += ';';
    s += std::to_string(ids[i]);
  }
  return s;
}

template <int D>
std::string json_point(const Vec<D>& p) {
  std::string s = "[";
  for (int d = 0; d < D; ++d) s += (d ? "," : "") + fmt_double(p[d]);
  return s + "]";
}

void write_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = open_or_throw(tmp);
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
  std::filesystem::rename(tmp, path);
}

}  // namespace

template <int D>
RunFolderSink<D>::RunFolderSink(const std::string& dir, RunMeta meta)
    : dir_(dir), meta_(std::move(meta)) {
  std::filesystem::create_directories(dir_);
  traj_ = std::make_unique<TrajectoryWriter<D>>(dir_ + "/trajectory.csv");
  paths_ = std::make_unique<PathsWriter<D>>(dir_ + "/paths.csv");
  steps_ = open_or_throw(dir_ + "/steps.csv");
  pushes_ = open_or_throw(dir_ + "/pushes.csv");
  std::fprintf(pushes_, "step,push,frontier_kind,frontier_x,frontier_y%s,tail,path_length,fence,"
                        "viewers,path\n",
               D == 3 ? ",frontier_z" : "");
  events_ = open_or_throw(dir_ + "/events.jsonl");
  std::fprintf(steps_, "step,frontier_kind,frontier_x,frontier_y%s,tail,path_length,moved,"
                       "pushes,duration_s,compute_ms,certify_ms,comm_components,sensing_components,"
                       "min_separation,min_clearance,fence,viewers,path%s\n",
               D == 3 ? ",frontier_z" : "",
               decentralized() ? ",messages,messages_per_robot,messages_discover,messages_tree,"
                                 "messages_frontier,messages_tail,messages_path,"
                                 "messages_degenerate,converge_sim_ms"
                               : "");
}

template <int D>
RunFolderSink<D>::~RunFolderSink() {
  if (steps_) std::fclose(steps_);
  if (pushes_) std::fclose(pushes_);
  if (events_) std::fclose(events_);
}

template <int D>
void RunFolderSink<D>::begin(std::span<const Vec<D>> pos, std::span<const RobotState> state) {
  traj_->write_step(0, pos, state);
}

template <int D>
void RunFolderSink<D>::step(const StepPlan<D>& plan, const StepStats& st,
                            std::span<const Vec<D>> pos, std::span<const RobotState> state) {
  const int every = meta_.trajectory_every;
  if (every == 1 || (every > 1 && st.step % every == 0)) {
    traj_->write_step(st.step, pos, state);
    written_step_ = st.step;
  } else {
    last_pos_.assign(pos.begin(), pos.end());
    last_state_.assign(state.begin(), state.end());
  }
  last_step_ = st.step;
  paths_->write_step(st.step, plan.moves);
  const bool planned = plan.status == PlanStatus::Moved;
  std::string row = std::to_string(st.step) + "," + (planned ? to_string(plan.kind) : "none");
  for (int d = 0; d < D; ++d) row += "," + (planned ? fmt_double(plan.frontier[d]) : "");
  row += "," + std::to_string(plan.tail) + "," + std::to_string(plan.path.size()) + "," +
         std::to_string(plan.moves.size()) + "," + std::to_string(st.pushes) + "," +
         fmt_double(st.duration_s) + "," +
         fmt_double(st.compute_ms) + "," + fmt_double(st.certify_ms) + "," +
         std::to_string(plan.comm_components) + "," + std::to_string(plan.sensing_components) +
         "," + fmt_double(st.min_separation) + "," + fmt_double(st.min_clearance) + "," +
         join_ids(plan.simplex) + "," + join_ids(plan.viewers) + "," + join_ids(plan.path);
  if (decentralized()) {
    const StepTraffic& t = plan.net;
    row += "," + std::to_string(t.messages) + "," +
           fmt_double(static_cast<double>(t.messages) / std::max(1, t.robots));
    for (std::size_t s = 1; s < t.by_stage.size(); ++s) row += "," + std::to_string(t.by_stage[s]);
    row += "," + fmt_double(t.converge_sim_ms);
  }
  row += "\n";
  std::fputs(row.c_str(), steps_);
  std::fflush(steps_);
  if (!planned) return;
  std::string pushes;
  const auto push_row = [&](int j, FrontierKind kind, const Vec<D>& f, int tail,
                            const std::vector<int>& simplex, const std::vector<int>& viewers,
                            const std::vector<int>& path) {
    pushes += std::to_string(st.step) + "," + std::to_string(j) + "," + to_string(kind);
    for (int d = 0; d < D; ++d) pushes += "," + fmt_double(f[d]);
    pushes += "," + std::to_string(tail) + "," + std::to_string(path.size()) + "," +
              join_ids(simplex) + "," + join_ids(viewers) + "," + join_ids(path) + "\n";
  };
  push_row(0, plan.kind, plan.frontier, plan.tail, plan.simplex, plan.viewers, plan.path);
  for (std::size_t j = 0; j < plan.later.size(); ++j) {
    const PushPlan<D>& p = plan.later[j];
    push_row(static_cast<int>(j) + 1, p.kind, p.frontier, p.tail, p.simplex, p.viewers, p.path);
  }
  std::fputs(pushes.c_str(), pushes_);
  std::fflush(pushes_);
}

template <int D>
void RunFolderSink<D>::event(const std::string& json_object) {
  std::fprintf(events_, "%s\n", json_object.c_str());
  std::fflush(events_);
}

template <int D>
void RunFolderSink<D>::violation(int step, const CertifyResult<D>& v,
                                 std::span<const Vec<D>> before, std::span<const Vec<D>> after) {
  std::string s = "{\"schema\":1,\"step\":" + std::to_string(step) + ",\"kind\":\"" + v.kind +
                  "\",\"robots\":[";
  for (std::size_t i = 0; i < v.robots.size(); ++i) s += (i ? "," : "") + std::to_string(v.robots[i]);
  s += "],\"detail\":\"" + v.detail + "\",\"before\":[";
  for (std::size_t i = 0; i < before.size(); ++i) s += (i ? "," : "") + json_point<D>(before[i]);
  s += "],\"after\":[";
  for (std::size_t i = 0; i < after.size(); ++i) s += (i ? "," : "") + json_point<D>(after[i]);
  s += "]}\n";
  write_atomic(dir_ + "/violation.json", s);
  // A scenario that reproduces the step: the positions before it, everything else as resolved.
  std::FILE* f = open_or_throw(dir_ + "/violation_positions.csv");
  std::fputs(D == 2 ? "x,y\n" : "x,y,z\n", f);
  for (const auto& p : before) {
    std::string row;
    for (int d = 0; d < D; ++d) row += (d ? "," : "") + fmt_double(p[d]);
    std::fprintf(f, "%s\n", row.c_str());
  }
  std::fclose(f);
}

std::string summary_json(const RunMeta& meta, const MissionSummary& s, int dim) {
  const std::vector<double>& g = s.goal.empty() ? meta.goal : s.goal;
  std::string goal = "[";
  for (std::size_t i = 0; i < g.size(); ++i) goal += (i ? "," : "") + fmt_double(g[i]);
  goal += "]";
  const double per_step = s.steps > 0 ? s.compute_ms_total / s.steps : 0.0;
  std::string j = "{\n";
  auto kv = [&](const std::string& k, const std::string& v, bool last = false) {
    j += "  \"" + k + "\": " + v + (last ? "\n" : ",\n");
  };
  kv("schema", "1");
  kv("status", std::string("\"") + to_string(s.status) + "\"");
  kv("steps", std::to_string(s.steps));
  kv("robots", std::to_string(s.robots));
  kv("dim", std::to_string(dim));
  kv("mode", "\"" + meta.mode + "\"");
  kv("scenario", "\"" + meta.scenario + "\"");
  kv("version", "\"" + meta.version + "\"");
  kv("seed", std::to_string(meta.seed));
  kv("map_seed", std::to_string(meta.map_seed));
  kv("heuristic", "\"" + meta.heuristic + "\"");
  kv("radius", fmt_double(meta.R));
  kv("robot_radius", fmt_double(meta.r));
  kv("max_speed", fmt_double(meta.max_speed));
  kv("delta", fmt_double(meta.delta));
  kv("goal", goal);
  kv("goal_region", std::string("\"") + to_string(s.goal_region) + "\"");
  kv("goal_radius", fmt_double(s.goal_radius));
  kv("final_mean_distance", fmt_double(s.final_mean_distance));
  kv("final_mean_goal_distance", fmt_double(s.final_mean_goal_distance));
  kv("final_max_distance", fmt_double(s.final_max_distance));
  kv("makespan_s", fmt_double(s.makespan_s));
  const std::optional<double>& lb = s.makespan_lower_bound_s;
  kv("makespan_lower_bound_s", lb ? fmt_double(*lb) : "null");
  kv("makespan_ratio", lb && *lb > 0 ? fmt_double(s.makespan_s / *lb) : "null");
  kv("pushes_total", std::to_string(s.pushes_total));
  kv("compute_ms_total", fmt_double(s.compute_ms_total));
  kv("compute_ms_per_step", fmt_double(per_step));
  kv("certify_ms_total", fmt_double(s.certify_ms_total));
  kv("min_separation", fmt_double(s.min_separation));
  kv("min_clearance", fmt_double(s.min_clearance));
  kv("messages_per_robot_per_step", fmt_double(s.messages_per_robot_per_step));
  if (meta.trajectory_every != 1) kv("trajectory_every", std::to_string(meta.trajectory_every));
  if (meta.mode != "centralized") {
    kv("messages_total", std::to_string(s.messages_total));
    kv("cancelled_steps", std::to_string(s.cancelled_steps));
    kv("network", "\"" + meta.network + "\"");
  }
  kv("violations", std::to_string(s.violations), true);
  j += "}\n";
  return j;
}

template <int D>
void RunFolderSink<D>::finish(const MissionSummary& s) {
  if (last_step_ > written_step_) {
    traj_->write_step(last_step_, last_pos_, last_state_);
    written_step_ = last_step_;
  }
  write_atomic(dir_ + "/summary.json", summary_json(meta_, s, D));
}

template class RunFolderSink<2>;
template class RunFolderSink<3>;

}  // namespace ripsnav
