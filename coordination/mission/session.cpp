#include "coordination/mission/session.hpp"

#include <ctime>
#include <filesystem>
#include <fstream>
#include <future>
#include <variant>

#include "coordination/mission/certificate.hpp"
#include "coordination/mission/heuristic.hpp"
#include "coordination/mission/placement.hpp"
#include "coordination/mission/run_folder.hpp"
#include "coordination/mission/world_env.hpp"
#include "geometry/assert.hpp"
#include "maps/input_error.hpp"
#include "maps/world_json.hpp"

namespace ripsnav {

PlannerDef planner_def(const Scenario& s) {
  PlannerDef pd;
  pd.R = s.radius;
  pd.delta = s.delta;
  pd.eta = s.planner.eta;
  pd.tail = s.planner.tail;
  pd.max_candidates = static_cast<int>(s.planner.max_candidates);
  pd.retry_candidates = static_cast<int>(s.planner.retry_candidates);
  pd.passage_candidates = s.planner.passage;
  pd.passage_relay = s.planner.passage_relay;
  pd.max_pushes = static_cast<int>(s.planner.pushes);
  pd.later_cap_per_component = s.planner.later_cap_per_component;
  return pd;
}

template <int D>
std::vector<Vec<D>> initial_positions(const Scenario& s, Environment<D>& env) {
  std::vector<Vec<D>> pos;
  if (s.robots.count > 0) {
    PlacementDef pd;
    pd.count = static_cast<int>(s.robots.count);
    pd.density = s.robots.density;
    pd.seed = s.robots.seed;
    try {
      pos = place_robots<D>(pd, scenario_point<D>(s.robots.start), s.radius,
                            RobotDef{s.robots.radius, s.robots.max_speed}, env);
    } catch (const PlacementError& e) {
      throw scenario_error(s, "robots.start", e.what());
    }
  } else {
    for (const auto& p : load_robot_positions(s)) pos.push_back(scenario_point<D>(p));
  }
  return pos;
}

// A fail id that can never name a robot (beyond the initial team plus every insertion before
// that step) is an input error; one that names a robot which may not exist (a refused insertion)
// is left to the mission, which ignores it with a warning.
template <int D>
std::vector<MissionEvent<D>> mission_events(const Scenario& s, std::int64_t initial) {
  std::vector<MissionEvent<D>> out;
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    MissionEvent<D> m;
    if (const auto* f = std::get_if<FailEvent>(&s.events[i])) {
      m.kind = MissionEventKind::Fail;
      m.step = static_cast<int>(f->step);
      m.count = static_cast<int>(f->count);
      std::int64_t possible = initial;
      for (const auto& other : s.events)
        if (const auto* in = std::get_if<InsertEvent>(&other); in && in->step <= f->step)
          possible +=
              in->positions.empty() ? in->count : static_cast<std::int64_t>(in->positions.size());
      for (const std::int64_t id : f->robots) {
        if (id >= possible)
          throw scenario_error(s, "events[" + std::to_string(i) + "]",
                               "events[" + std::to_string(i) + "].fail.robots: robot " +
                                   std::to_string(id) + " does not exist at step " +
                                   std::to_string(f->step) + " (at most " +
                                   std::to_string(possible) + " robots, ids from 0)");
        m.robots.push_back(static_cast<int>(id));
      }
    } else if (const auto* in = std::get_if<InsertEvent>(&s.events[i])) {
      m.kind = MissionEventKind::Insert;
      m.step = static_cast<int>(in->step);
      m.count = static_cast<int>(in->count);
      for (const auto& p : in->positions) m.positions.push_back(scenario_point<D>(p));
    } else {
      const auto& g = std::get<GoalEvent>(s.events[i]);
      m.kind = MissionEventKind::Goal;
      m.step = static_cast<int>(g.step);
      m.goal = scenario_point<D>(g.position);
    }
    out.push_back(std::move(m));
  }
  return out;
}

template <int D>
std::unique_ptr<GoalHeuristic<D>> scenario_heuristic(const Scenario& s, Environment<D>& env,
                                                     const Vec<D>& goal) {
  return s.heuristic == Heuristic::Geodesic ? make_geodesic<D>(env, goal, {}, s.robots.radius)
                                            : make_euclidean<D>(goal);
}

std::string scenario_name(const Scenario& s) {
  const std::string stem = std::filesystem::path(s.file).stem().string();
  return stem.empty() ? "scenario" : stem;
}

std::string default_run_dir(const Scenario& s, std::uint64_t seed) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  std::string base = "runs/" + scenario_name(s) + "-s" + std::to_string(seed) + "-" + stamp;
  std::string dir = base;
  for (int k = 2; std::filesystem::exists(dir); ++k) dir = base + "-" + std::to_string(k);
  return dir;
}

void write_resolved_scenario(const std::string& path, const Scenario& s, const std::string& version) {
  std::ofstream f(path);
  if (!f) throw InputError(path, 0, 0, "cannot create file");
  f << "# ripsnav " << version << "\n" << resolved_yaml(s);
  if (!f) throw InputError(path, 0, 0, "cannot write file");
}

namespace {

// Forwards to the run folder (when there is one) and reports warnings to the session's caller.
template <int D>
class SessionSink final : public MissionSink<D> {
 public:
  SessionSink(std::unique_ptr<RunFolderSink<D>> folder, std::function<void(const std::string&)> warn)
      : folder_(std::move(folder)), warn_(std::move(warn)) {}
  void begin(std::span<const Vec<D>> p, std::span<const RobotState> st) override {
    if (folder_) folder_->begin(p, st);
  }
  void step(const StepPlan<D>& plan, const StepStats& st, std::span<const Vec<D>> pos,
            std::span<const RobotState> state) override {
    if (folder_) folder_->step(plan, st, pos, state);
  }
  void event(const std::string& e) override {
    if (folder_) folder_->event(e);
  }
  void warning(const std::string& w) override {
    if (warn_) warn_(w);
    if (folder_) folder_->warning(w);
  }
  void violation(int s, const CertifyResult<D>& v, std::span<const Vec<D>> b,
                 std::span<const Vec<D>> a) override {
    if (folder_) folder_->violation(s, v, b, a);
  }
  void finish(const MissionSummary& s) override {
    if (folder_) folder_->finish(s);
  }

 private:
  std::unique_ptr<RunFolderSink<D>> folder_;
  std::function<void(const std::string&)> warn_;
};

template <int D>
void fill_result(const StepPlan<D>& plan, const StepStats& st, StepResult& out) {
  const auto point = [](const Vec<D>& p, std::vector<double>& v) {
    for (int d = 0; d < D; ++d) v.push_back(p[d]);
  };
  out = StepResult{};
  out.step = st.step;
  out.recorded = true;
  out.status = plan.status;
  out.kind = plan.kind;
  out.bridge = plan.bridge;
  if (!plan.moves.empty()) point(plan.frontier, out.frontier);
  out.simplex = plan.simplex;
  out.viewers = plan.viewers;
  out.path = plan.path;
  out.tail = plan.tail;
  for (const Move<D>& mv : plan.moves) {
    out.move_robot.push_back(mv.robot);
    point(mv.from, out.move_from);
    point(mv.to, out.move_to);
    out.move_push.push_back(mv.push);
    out.move_t_start.push_back(mv.t_start);
    out.move_t_end.push_back(mv.t_end);
  }
  out.pushes = push_count(plan);
  for (const PushPlan<D>& p : plan.later) {
    StepResult::Push q;
    q.kind = p.kind;
    point(p.frontier, q.frontier);
    q.simplex = p.simplex;
    q.viewers = p.viewers;
    q.path = p.path;
    q.tail = p.tail;
    out.later.push_back(std::move(q));
  }
  out.comm_components = plan.comm_components;
  out.sensing_components = plan.sensing_components;
  out.motion_components = plan.motion_components;
  out.num_fences = plan.num_fences;
  out.candidates_examined = plan.candidates_examined;
  out.messages = plan.decentralized ? plan.net.messages : 0;
  out.stats = st;
}

// An array of points as its coordinates: Vec<D> is D packed doubles.
template <int D>
std::span<const double> as_doubles(std::span<const Vec<D>> p) {
  static_assert(sizeof(Vec<D>) == D * sizeof(double));
  return {p.empty() ? nullptr : p[0].data(), p.size() * D};
}

// world.json of the run folder, written on its own thread while the environment, certificate and
// heuristic are built (a scanned building of 700,000 triangles writes about 100 MB); an invalid
// future without a run folder.
template <int D>
std::future<void> start_world_json(const SessionOptions& o, const WorldOf<D>& world) {
  if (o.out.empty()) return {};
  std::filesystem::create_directories(o.out);
  return std::async(std::launch::async,
                    [path = o.out + "/world.json", &world] { write_world_json(path, world); });
}

}  // namespace

// One dimension's mission: everything the run needs, owned in construction order.
template <int D>
struct SessionDim {
  SessionDim(const Scenario& s, const WorldOf<D>& world, const SessionOptions& o, PlannerSource& src);

  std::future<void> world_json;  // first: the writing overlaps everything below
  WorldEnvironment<D> env;
  MissionDef<D> def;
  std::unique_ptr<GoalHeuristic<D>> h;
  Certifier<D> cert;
  RunMeta meta;  // summary.json's header fields, with or without a run folder
  std::unique_ptr<SessionSink<D>> sink;
  std::unique_ptr<MissionRun<D>> run;
};

template <int D>
SessionDim<D>::SessionDim(const Scenario& s, const WorldOf<D>& world, const SessionOptions& o,
                          PlannerSource& src)
    : world_json(start_world_json<D>(o, world)),
      env(world, s.robots.radius, s.radius),
      cert(world, CertDef{s.radius, s.robots.radius, s.robots.max_speed}) {
  std::vector<Vec<D>> pos = initial_positions<D>(s, env);
  def.planner = planner_def(s);
  def.robot = RobotDef{s.robots.radius, s.robots.max_speed};
  def.goal = scenario_point<D>(s.goal.position);
  def.events = mission_events<D>(s, static_cast<std::int64_t>(pos.size()));
  def.event_seed = s.robots.seed;
  // An auto goal region holds the team at its largest: the initial robots and every insertion.
  std::int64_t team_max = static_cast<std::int64_t>(pos.size());
  for (const auto& e : def.events)
    if (e.kind == MissionEventKind::Insert)
      team_max += e.positions.empty() ? e.count : static_cast<std::int64_t>(e.positions.size());
  def.goal_radius = goal_radius(s, team_max);
  def.goal_region = goal_region(s);
  if (def.goal_region == GoalRegion::Geodesic && !s.goal.radius) {
    def.goal_region_team = team_max;
    def.goal_region_spacing = s.radius - s.delta;
  }
  def.max_steps = static_cast<int>(s.max_steps);
  def.certify = o.certify;
  def.overlap_certificate = src.plans_ahead;
  def.motion = s.planner.motion;
  if (src.validate) src.validate(static_cast<int>(pos.size()));
  const PlannerFactory<D>& make = [&src]() -> const PlannerFactory<D>& {
    if constexpr (D == 2) return src.make2; else return src.make3;
  }();
  RIPSNAV_ASSERT(static_cast<bool>(make), "PlannerSource has no planner for this dimension");
  def.make_planner = [this, make](Environment<D>& e) { return make(def.planner, def.robot, e); };
  h = scenario_heuristic<D>(s, env, def.goal);

  meta.scenario = scenario_name(s);
  meta.version = o.version;
  meta.seed = s.robots.seed;
  meta.map_seed = s.map.seed;
  meta.R = s.radius;
  meta.r = s.robots.radius;
  meta.max_speed = s.robots.max_speed;
  meta.delta = s.delta;
  meta.goal_radius = def.goal_radius;
  meta.goal = s.goal.position;
  meta.heuristic = to_string(s.heuristic);
  meta.mode = src.mode;
  meta.network = src.network;
  meta.trajectory_every = o.trajectory_every;
  std::unique_ptr<RunFolderSink<D>> folder;
  if (!o.out.empty()) {
    write_resolved_scenario(o.out + "/scenario.resolved.yaml", s, o.version);
    world_json.get();  // rethrows a failed write
    folder = std::make_unique<RunFolderSink<D>>(o.out, meta);
  }
  sink = std::make_unique<SessionSink<D>>(std::move(folder), o.on_warning);
  const CertificateResult initial = cert.configuration(0, pos);
  if (!initial.ok())
    throw scenario_error(s, "robots.positions",
                         std::string("the initial configuration violates the certificate: ") +
                             initial.violation.detail);
  const CertifyFn<D> certify = [this](int step, std::span<const Vec<D>> before,
                                      std::span<const Move<D>> moves, std::span<const Vec<D>> after,
                                      const TeamFlags& team) {
    CertifyResult<D> out;
    const CertificateResult res = cert.step(step, before, moves, after, team);
    if (!res.ok()) {
      out.ok = false;
      out.kind = to_string(res.violation.kind);
      out.robots = res.violation.robots;
      out.detail = res.violation.detail;
    }
    return out;
  };
  const HeuristicFn<D> heuristic_for = [this, &s](const Vec<D>& goal) {
    return scenario_heuristic<D>(s, env, goal);
  };
  run = std::make_unique<MissionRun<D>>(def, env, *h, std::move(pos), certify, *sink, o.interrupt,
                                        heuristic_for);
}

struct Session::Impl {
  Scenario scenario;
  SessionOptions options;
  PlannerSource source;
  std::unique_ptr<ScenarioWorld> world;  // outlives the dimension part, which refers to it
  std::unique_ptr<SessionDim<2>> d2;
  std::unique_ptr<SessionDim<3>> d3;
  StepResult last;

  template <class F>
  decltype(auto) visit(F&& f) const {
    return d2 ? f(*d2) : f(*d3);
  }
};

Session::Session(const Scenario& scenario, const SessionOptions& options, PlannerSource source)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.scenario = scenario;
  m.options = options;
  m.source = std::move(source);
  // The planners' own cap on pushes per step: the resolved scenario says what runs.
  const std::int64_t cap = m.source.max_pushes;
  if (cap > 0 && (m.scenario.planner.pushes == 0 || m.scenario.planner.pushes > cap)) {
    if (m.scenario.planner.pushes > cap && m.options.on_warning)
      m.options.on_warning("planner.pushes: " + std::to_string(m.scenario.planner.pushes) +
                           " resolved to " + std::to_string(cap) + " (the " + m.source.mode +
                           " runtime plans at most " + std::to_string(cap) + " per step)");
    m.scenario.planner.pushes = cap;
  }
  m.world = std::make_unique<ScenarioWorld>(load_world(m.scenario));
  check_against_world(m.scenario, *m.world);
  if (m.options.on_warning)
    for (const auto& w : m.world->warnings) m.options.on_warning(w);
  if (m.scenario.dim == 2)
    m.d2 = std::make_unique<SessionDim<2>>(m.scenario, std::get<World2>(m.world->world), m.options, m.source);
  else
    m.d3 = std::make_unique<SessionDim<3>>(m.scenario, std::get<World3>(m.world->world), m.options, m.source);
}

Session::~Session() = default;
Session::Session(Session&&) noexcept = default;
Session& Session::operator=(Session&&) noexcept = default;

int Session::dim() const { return impl_->scenario.dim; }
int Session::robots() const {
  return impl_->visit([](auto& d) { return static_cast<int>(d.run->positions().size()); });
}
int Session::step_count() const { return impl_->visit([](auto& d) { return d.run->steps(); }); }
bool Session::done() const { return impl_->visit([](auto& d) { return d.run->over(); }); }
MissionStatus Session::status() const {
  return impl_->visit([](auto& d) { return d.run->summary().status; });
}
std::span<const double> Session::positions() const {
  return impl_->visit([](auto& d) { return as_doubles(d.run->positions()); });
}
std::span<const RobotState> Session::states() const {
  return impl_->visit([](auto& d) { return d.run->states(); });
}
std::vector<double> Session::goal() const {
  return impl_->visit([](auto& d) {
    const auto& g = d.run->goal();
    return std::vector<double>(g.data(), g.data() + g.size());
  });
}
double Session::goal_radius() const { return impl_->visit([](auto& d) { return d.run->goal_radius(); }); }
const std::string& Session::dir() const { return impl_->options.out; }
const Scenario& Session::scenario() const { return impl_->scenario; }

const StepResult& Session::step() {
  Impl& m = *impl_;
  m.visit([&m](auto& d) {
    const int before = d.run->last_stats().step;  // recorded steps only increase
    d.run->step();
    if (d.run->last_stats().step != before)
      fill_result(d.run->last_plan(), d.run->last_stats(), m.last);
    else
      m.last = StepResult{};
  });
  return m.last;
}

const MissionSummary& Session::run(int max_steps, const std::function<bool(const StepResult&)>& callback) {
  for (int k = 0; (max_steps < 0 || k < max_steps) && !done(); ++k) {
    const StepResult& r = step();
    if (callback && !callback(r)) {
      stop();
      break;
    }
  }
  return finish();
}

void Session::stop() {
  impl_->visit([](auto& d) { d.run->stop(); });
}

std::string Session::summary_json() const {
  const int dim = impl_->scenario.dim;
  return impl_->visit([dim](auto& d) { return ripsnav::summary_json(d.meta, d.run->summary(), dim); });
}

const MissionSummary& Session::finish() {
  return impl_->visit([](auto& d) -> const MissionSummary& { return d.run->finish(); });
}

template std::vector<Vec2> initial_positions<2>(const Scenario&, Environment<2>&);
template std::vector<Vec3> initial_positions<3>(const Scenario&, Environment<3>&);
template std::vector<MissionEvent<2>> mission_events<2>(const Scenario&, std::int64_t);
template std::vector<MissionEvent<3>> mission_events<3>(const Scenario&, std::int64_t);
template std::unique_ptr<GoalHeuristic<2>> scenario_heuristic<2>(const Scenario&, Environment<2>&, const Vec2&);
template std::unique_ptr<GoalHeuristic<3>> scenario_heuristic<3>(const Scenario&, Environment<3>&, const Vec3&);

}  // namespace ripsnav
