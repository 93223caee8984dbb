#include "coordination/mission/check_run.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "coordination/mission/run_io.hpp"
#include "geometry/predicates.hpp"
#include "geometry/sensing.hpp"
#include "maps/input_error.hpp"
#include "maps/world_json.hpp"

namespace ripsnav {
namespace {

struct Radii {
  double R = 0, r = 0, max_speed = 1;
  bool partitioned = false;  // summary.json status "partitioned"
};

int line_of_byte(const std::string& text, std::size_t byte) {
  int line = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

double number_key(const nlohmann::json& root, const std::string& path, const char* key,
                  bool allow_zero, const char* meaning) {
  const auto it = root.find(key);
  if (it == root.end()) {
    throw InputError(path, std::string("missing key '") + key + "' (" + meaning + ")");
  }
  const bool ok = it->is_number() && std::isfinite(it->get<double>()) &&
                  (allow_zero ? it->get<double>() >= 0 : it->get<double>() > 0);
  if (!ok) {
    throw InputError(path, std::string("expected a finite number ") +
                               (allow_zero ? ">= 0" : "> 0") + " for '" + key + "', got " +
                               it->dump());
  }
  return it->get<double>();
}

Radii read_radii(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file (needed for radius and robot_radius)");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, line_of_byte(text, e.byte), "expected valid JSON");
  }
  if (!root.is_object()) throw InputError(path, 1, "expected a JSON object");
  Radii out;
  out.R = number_key(root, path, "radius", false, "the communication radius R");
  out.r = number_key(root, path, "robot_radius", true, "the robot radius r");
  out.max_speed = number_key(root, path, "max_speed", false, "the robots' speed bound");
  const auto st = root.find("status");
  out.partitioned = st != root.end() && st->is_string() && st->get<std::string>() == "partitioned";
  const auto every = root.find("trajectory_every");
  if (every != root.end() && !(every->is_number_integer() && every->get<int>() == 1))
    throw InputError(path, "trajectory_every is " + every->dump() +
                               ": trajectory.csv lacks steps; check needs every step (run with "
                               "--trajectory-every 1)");
  return out;
}

std::string describe(const Violation& v) {
  std::string robots;
  for (std::size_t i = 0; i < v.robots.size(); ++i) {
    robots += (i ? ", " : "") + std::to_string(v.robots[i]);
  }
  if (!robots.empty()) robots = " (robots " + robots + ")";
  return "violation at step " + std::to_string(v.step) + ": " + to_string(v.kind) + robots + ": " +
         v.detail + "\n";
}

std::vector<std::uint8_t> active_flags(const std::vector<RobotState>& state) {
  std::vector<std::uint8_t> a(state.size());
  for (std::size_t i = 0; i < state.size(); ++i) a[i] = state[i] == RobotState::Active;
  return a;
}

// Component label per robot of the sensing graph of the active robots (-1 for failed ones), in
// order of the smallest member id: the groups declared after a failure. Sensing, not only
// communication: a failed body still blocks the line between its neighbours, so the sensing graph
// can split while the communication graph stays connected (the mission's partition rule).
template <int D>
std::vector<int> sensing_groups(SensingScene<D>& scene, double R, std::span<const Vec<D>> pos,
                                std::span<const std::uint8_t> active) {
  const int n = static_cast<int>(pos.size());
  std::vector<int> by_x;
  for (int i = 0; i < n; ++i)
    if (active[static_cast<std::size_t>(i)]) by_x.push_back(i);
  std::sort(by_x.begin(), by_x.end(), [&](int a, int b) { return pos[a][0] < pos[b][0]; });
  std::vector<Edge> comm;
  for (std::size_t a = 0; a < by_x.size(); ++a) {
    for (std::size_t b = a + 1; b < by_x.size() && pos[by_x[b]][0] - pos[by_x[a]][0] <= 2 * R;
         ++b) {
      const int i = std::min(by_x[a], by_x[b]), j = std::max(by_x[a], by_x[b]);
      if (compare_distance<D>(pos[i], pos[j], R) != Sign::Positive) comm.push_back({i, j});
    }
  }
  std::sort(comm.begin(), comm.end());
  scene.update_robots(pos);
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int v) {
    while (parent[static_cast<std::size_t>(v)] != v) v = parent[static_cast<std::size_t>(v)];
    return v;
  };
  for (const Edge& e : scene.sensing_edges(comm)) {
    const int a = find(e[0]), b = find(e[1]);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  std::vector<int> label(static_cast<std::size_t>(n), -1), of_root(static_cast<std::size_t>(n), -1);
  int next = 0;
  for (int i = 0; i < n; ++i) {
    if (!active[static_cast<std::size_t>(i)]) continue;
    int& l = of_root[static_cast<std::size_t>(find(i))];
    if (l < 0) l = next++;
    label[static_cast<std::size_t>(i)] = l;
  }
  return label;
}

// Step-by-step verification.
template <int D>
RunCheck check_run(const WorldOf<D>& world, const Radii& radii, const std::string& dir,
              bool per_component) {
  const std::string tpath = dir + "/trajectory.csv";
  const std::string ppath = dir + "/paths.csv";
  TrajectoryReader<D> traj(tpath);
  PathsReader<D> paths(ppath);
  // The independent re-check of a finished run decides every sight line at every step.
  Certifier<D> cert(world, CertDef{.R = radii.R, .r = radii.r, .max_speed = radii.max_speed,
                                   .from_scratch = true});

  TrajectoryStep<D> prev, cur;
  traj.next(prev);  // at least one step, or InputError
  std::vector<std::uint8_t> active(prev.positions.size(), 1);
  std::vector<int> partition;
  std::unique_ptr<SensingScene<D>> scene;
  // Failures (and insertions) change the declared partition: the sensing components of the
  // active robots when the change takes effect, at the start of the step (on `start`).
  auto flags_for = [&](const TrajectoryStep<D>& s, std::span<const Vec<D>> start) {
    auto now = active_flags(s.state);
    if (per_component && now != active) {
      if (!scene) scene = std::make_unique<SensingScene<D>>(world, radii.r);
      partition = sensing_groups<D>(*scene, radii.R, start, now);
    }
    active = std::move(now);
    return TeamFlags{active, partition};
  };

  CertificateResult res = cert.configuration(0, prev.positions, flags_for(prev, prev.positions));
  StepMoves<D> pm;
  bool have_moves = paths.next(pm);
  const std::vector<Move<D>> none;
  while (res.ok() && traj.next(cur)) {
    const bool mine = have_moves && pm.step == cur.step;
    const int n = static_cast<int>(cur.positions.size());
    if (mine) {
      for (std::size_t k = 0; k < pm.moves.size(); ++k) {
        if (pm.moves[k].robot >= n) {
          throw InputError(ppath, pm.lines[k],
                           "expected a robot id < " + std::to_string(n) + " (" + tpath + " has " +
                               std::to_string(n) + " robots at step " + std::to_string(cur.step) +
                               "), got " + std::to_string(pm.moves[k].robot));
        }
      }
    }
    // Robots that joined at this step start it where their first move starts, else where they
    // end it.
    for (int i = static_cast<int>(prev.positions.size()); i < n; ++i) {
      Vec<D> start = cur.positions[static_cast<std::size_t>(i)];
      if (mine) {
        const auto first = std::find_if(pm.moves.begin(), pm.moves.end(),
                                        [i](const Move<D>& m) { return m.robot == i; });
        if (first != pm.moves.end()) start = first->from;
      }
      prev.positions.push_back(start);
    }
    res = cert.step(cur.step, prev.positions, mine ? pm.moves : none, cur.positions,
                    flags_for(cur, prev.positions));
    if (mine) have_moves = paths.next(pm);
    std::swap(prev, cur);
  }
  RunCheck out;
  out.steps = prev.step;
  out.robots = static_cast<int>(prev.positions.size());
  if (!res.ok()) {
    out.clean = false;
    out.violation = res.violation;
    out.line = describe(res.violation);
    return out;
  }
  if (have_moves) {
    throw InputError(ppath, pm.lines.front(),
                     "expected no moves after step " + std::to_string(prev.step) +
                         " (the last step of " + tpath + "), got moves of step " +
                         std::to_string(pm.step));
  }
  out.line = "clean: " + std::to_string(prev.step) + " steps, " +
             std::to_string(prev.positions.size()) + " robots\n";
  return out;
}

}  // namespace

RunCheck check_run_folder(const std::string& dir, bool per_component) {
  // summary.json first: without R and r nothing can be checked.
  const Radii radii = read_radii(dir + "/summary.json");
  const AnyWorld world = read_world_json(dir + "/world.json");
  // A mission that ended `partitioned` declared its groups: check them without being asked.
  per_component = per_component || radii.partitioned;
  if (const auto* w2 = std::get_if<World2>(&world)) return check_run<2>(*w2, radii, dir, per_component);
  return check_run<3>(std::get<World3>(world), radii, dir, per_component);
}

}  // namespace ripsnav
