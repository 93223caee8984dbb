// ripsnav bench fig6.1 [--out DIR] [--seed S] [--size WxH]
//
// Thesis Fig. 6.1: the 35-robot thesis-dense mission (the built-in default of `ripsnav run`,
// robot seed S) into DIR/run, eight snapshots chosen from its events.jsonl and steps.csv, each
// rendered by the render library to DIR/panels/, laid out 2 x 4 as DIR/fig6_1.png with their step
// and phase, and listed in DIR/fig6_1_steps.csv (panel,phase,step).
//
// Panel steps are trajectory steps. Frame k draws the positions after step k with the plan of
// steps.csv row k+1, so a phase that is defined by a plan row s is shown as frame s-1 (the frame
// that draws that plan). With e = the first corridor_entered row, l = the last corridor_left row
// (the last row when the mission ends in corridor mode) and F = the last step:
//   1 band forms           0
//   2 band forms           the first step at which the team's extent along the start->goal
//                          direction exceeds its initial extent by R (the team has spread)
//   3 deforms              midway between panels 2 and 4
//   4 gathers at corridor  e - 1: the team as it is when the planner first takes a degenerate
//                          frontier
//   5 passes corridor      d - 1, d the degenerate row of steps.csv in [e, l] nearest the middle
//                          of that span (the earlier one on a tie)
//   6 re-forms             l: the first step after the last corridor_left, planned on a fence
//   7 deforms              midway between panels 6 and 8
//   8 gathers at goal      F
// A row is degenerate when any of its pushes took a degenerate-* frontier: pushes.csv has every
// push of a step (steps.csv's frontier_kind is push 0's, and is all there is without pushes.csv).
// Each panel draws every push of the plan it shows (the renderer's overlay).
// Without corridor events the eight steps are spaced evenly over 0..F (a note on stderr says so).
// Coinciding steps are then pushed apart (each at least one after the one before, the last at
// most F), so the eight steps are always distinct and ascending; that needs F >= 7.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/bench_cmds.hpp"
#include "cli/bench_support.hpp"
#include "cli/commands.hpp"
#include "maps/input_error.hpp"
#include "maps/scenario.hpp"
#include "render/image.hpp"
#include "render/png_writer.hpp"
#include "render/sequence.hpp"
#include "render/text.hpp"

namespace ripsnav::cli::bench {
namespace {

namespace fs = std::filesystem;

constexpr int kPanels = 8;
constexpr int kColumns = 4;

struct Fig61Options {
  std::string out = "bench-out/fig6.1";
  std::int64_t seed = 1;
  std::string size = "480x640";
  // The thesis's figure is of one push per step (its corridor phases need push 0 to go
  // degenerate); `auto` draws today's several-push mission.
  std::string pushes = "1";
  std::string scenario;  // hidden: a scenario file instead of the built-in mission (tests)
  std::string run;       // hidden: a finished run folder instead of running a mission (tests)
};

struct Panel {
  std::string phase;
  int step = 0;
};

// What the step choice reads from the run folder.
struct RunFacts {
  int last_step = 0;
  double R = 0;
  std::vector<int> entered, left;  // corridor event rows, ascending
  std::map<int, bool> degenerate;  // steps.csv row -> some push's frontier_kind is degenerate-*
  std::vector<double> extent;      // per trajectory step: extent along start->goal
};

std::pair<int, int> parse_size(const std::string& text) {
  const auto x = text.find('x');
  if (x != std::string::npos) {
    const auto w = to_double(text.substr(0, x)), h = to_double(text.substr(x + 1));
    auto ok = [](std::optional<double> v) {
      return v && *v >= 64 && *v <= 4096 && *v == std::floor(*v);
    };
    if (ok(w) && ok(h)) return {static_cast<int>(*w), static_cast<int>(*h)};
  }
  throw InputError(
      "--size",
      "expected WIDTHxHEIGHT with integers in 64..4096, e.g. 480x640, got '" + text + "'");
}

// The integer after "key": in a JSON line, or nullopt.
std::optional<int> json_int(const std::string& line, const std::string& key) {
  const auto at = line.find("\"" + key + "\":");
  if (at == std::string::npos) return std::nullopt;
  const auto v = to_double(
      line.substr(at + key.size() + 3, line.find_first_of(",}", at) - (at + key.size() + 3)));
  if (!v) return std::nullopt;
  return static_cast<int>(*v);
}

RunFacts read_facts(const std::string& run) {
  RunFacts f;
  const auto summary = read_summary_fields(run + "/summary.json");
  auto field = [&](const std::string& k) {
    const auto it = summary.find(k);
    const auto v = it == summary.end() ? std::nullopt : to_double(it->second);
    if (!v) throw std::runtime_error(run + "/summary.json: no " + k);
    return *v;
  };
  f.last_step = static_cast<int>(field("steps"));
  f.R = field("radius");
  std::vector<double> goal;
  if (const auto it = summary.find("goal"); it != summary.end() && it->second.size() > 2)
    for (const auto& c : split(it->second.substr(1, it->second.size() - 2), ','))
      if (const auto v = to_double(c)) goal.push_back(*v);

  std::ifstream events(run + "/events.jsonl");
  std::string line;
  while (std::getline(events, line)) {
    const auto step = json_int(line, "step");
    if (!step) continue;
    if (line.find("\"event\":\"corridor_entered\"") != std::string::npos)
      f.entered.push_back(*step);
    if (line.find("\"event\":\"corridor_left\"") != std::string::npos) f.left.push_back(*step);
  }

  // Every row of steps.csv, then every push of pushes.csv (when the run folder has it).
  for (const char* name : {"/steps.csv", "/pushes.csv"}) {
    const auto csv = read_csv(run + name);
    if (!csv && std::string(name) == "/pushes.csv") break;
    if (!csv || csv->col("step") < 0 || csv->col("frontier_kind") < 0)
      throw std::runtime_error(run + name + ": no step and frontier_kind columns");
    for (const auto& row : csv->rows) {
      if (const auto s = to_double(row[static_cast<std::size_t>(csv->col("step"))])) {
        bool& deg = f.degenerate[static_cast<int>(*s)];
        deg = deg ||
              row[static_cast<std::size_t>(csv->col("frontier_kind"))].starts_with("degenerate");
      }
    }
  }

  // Extent of the team along the direction from its step-0 centroid to the goal.
  const auto traj = read_csv(run + "/trajectory.csv");
  if (!traj || traj->col("step") < 0 || traj->col("x") < 0)
    throw std::runtime_error(run + "/trajectory.csv: no step and x columns");
  const int dim = traj->col("z") >= 0 ? 3 : 2;
  const char* axes[] = {"x", "y", "z"};
  std::map<int, std::vector<std::vector<double>>> pos;
  for (const auto& row : traj->rows) {
    const auto s = to_double(row[static_cast<std::size_t>(traj->col("step"))]);
    if (!s) continue;
    std::vector<double> p;
    for (int d = 0; d < dim; ++d)
      p.push_back(to_double(row[static_cast<std::size_t>(traj->col(axes[d]))]).value_or(0.0));
    pos[static_cast<int>(*s)].push_back(p);
  }
  if (pos.empty() || static_cast<int>(goal.size()) != dim) return f;
  std::vector<double> dir(static_cast<std::size_t>(dim), 0.0);
  for (const auto& p : pos.begin()->second)
    for (int d = 0; d < dim; ++d) dir[d] -= p[d] / static_cast<double>(pos.begin()->second.size());
  double norm = 0;
  for (int d = 0; d < dim; ++d) norm += (dir[d] + goal[d]) * (dir[d] + goal[d]);
  for (int d = 0; d < dim; ++d) dir[d] = norm > 0 ? (dir[d] + goal[d]) / std::sqrt(norm) : 0.0;
  for (const auto& [step, team] : pos) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : team) {
      double t = 0;
      for (int d = 0; d < dim; ++d) t += p[d] * dir[d];
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    f.extent.resize(static_cast<std::size_t>(step) + 1, 0.0);
    f.extent[static_cast<std::size_t>(step)] = hi - lo;
  }
  return f;
}

// The rule in the header comment. `evenly` tells whether the corridor-free fallback was used.
std::vector<Panel> pick_panels(const RunFacts& f, bool& evenly) {
  const int F = f.last_step;
  std::vector<Panel> p;
  int first_deg = -1;
  for (const auto& [row, deg] : f.degenerate)
    if (deg && first_deg < 0) first_deg = row;
  evenly = f.entered.empty() || first_deg < 0;
  if (evenly) {
    for (int i = 0; i < kPanels; ++i)
      p.push_back({i == 0             ? "band forms"
                   : i == kPanels - 1 ? "gathers at goal"
                                      : "moves",
                   static_cast<int>(std::lround(static_cast<double>(i) * F / (kPanels - 1)))});
  } else {
    const int e = f.entered.front();
    const int l = f.left.empty() || f.left.back() < e ? F : f.left.back();
    const int gather = std::max(0, e - 1);
    int spread = -1;
    for (std::size_t k = 1; k < f.extent.size() && static_cast<int>(k) < gather; ++k) {
      if (f.extent[k] > f.extent[0] + f.R) {
        spread = static_cast<int>(k);
        break;
      }
    }
    if (spread < 0) spread = gather / 2;
    const double mid = 0.5 * (e + l);
    int pass = -1;
    for (const auto& [row, deg] : f.degenerate)
      if (deg && row >= e && row <= l && (pass < 0 || std::abs(row - mid) < std::abs(pass - mid)))
        pass = row;
    if (pass < 0) pass = e;
    const int reform = std::min(l, F);
    p = {{"band forms", 0},
         {"band forms", spread},
         {"deforms", (spread + gather) / 2},
         {"gathers at corridor", gather},
         {"passes corridor", std::max(0, pass - 1)},
         {"re-forms", reform},
         {"deforms", (reform + F) / 2},
         {"gathers at goal", F}};
  }
  // Distinct and ascending: push forward, then pull back under F.
  for (int i = 1; i < kPanels; ++i) p[i].step = std::max(p[i].step, p[i - 1].step + 1);
  p[kPanels - 1].step = std::min(p[kPanels - 1].step, F);
  for (int i = kPanels - 2; i >= 0; --i) p[i].step = std::min(p[i].step, p[i + 1].step - 1);
  return p;
}

// Draws one line of text with its top left at (x, y), clipped to the image.
void draw_text(render::Image& img, const render::GlyphAtlas& atlas, const std::string& text, int x,
               int y, render::Rgb8 color) {
  std::vector<render::GlyphQuad> quads;
  atlas.layout(text, quads);
  const int aw = atlas.width(), ah = atlas.height();
  for (const auto& q : quads) {
    const int gx = static_cast<int>(std::lround(q.u0 * static_cast<float>(aw)));
    const int gy = static_cast<int>(std::lround(q.v0 * static_cast<float>(ah)));
    const int w = static_cast<int>(q.x1 - q.x0), h = static_cast<int>(q.y1 - q.y0);
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        const int px = x + static_cast<int>(q.x0) + i, py = y + static_cast<int>(q.y0) + j;
        if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
        const int a = atlas.pixels()[static_cast<std::size_t>(gy + j) * aw + (gx + i)];
        std::uint8_t* c = &img.rgb[(static_cast<std::size_t>(py) * img.width + px) * 3];
        const std::uint8_t rgb[3] = {color.r, color.g, color.b};
        for (int k = 0; k < 3; ++k)
          c[k] = static_cast<std::uint8_t>((c[k] * (255 - a) + rgb[k] * a + 127) / 255);
      }
    }
  }
}

// Panels in a 2 x 4 grid, each under a label bar "N  phase  (step K)".
render::Image montage(const std::vector<render::Image>& panels, const std::vector<Panel>& meta) {
  constexpr int kGap = 8, kLabel = 30, kFontPx = 18;
  const int w = panels[0].width, h = panels[0].height;
  const int rows = (kPanels + kColumns - 1) / kColumns;
  render::Image img(kColumns * w + (kColumns + 1) * kGap, rows * (kLabel + h) + (rows + 1) * kGap);
  std::fill(img.rgb.begin(), img.rgb.end(), std::uint8_t{255});
  const render::GlyphAtlas atlas(render::kDefaultFont, kFontPx);
  for (int i = 0; i < kPanels; ++i) {
    const int x0 = kGap + (i % kColumns) * (w + kGap);
    const int y0 = kGap + (i / kColumns) * (kLabel + h + kGap);
    draw_text(img, atlas,
              std::to_string(i + 1) + "  " + meta[i].phase + "  (step " +
                  std::to_string(meta[i].step) + ")",
              x0 + 4, y0 + (kLabel - atlas.line_height()) / 2, {20, 20, 20});
    const render::Image& p = panels[static_cast<std::size_t>(i)];
    for (int y = 0; y < std::min(h, p.height); ++y)
      std::copy_n(&p.rgb[static_cast<std::size_t>(y) * p.width * 3], std::min(w, p.width) * 3,
                  &img.rgb[(static_cast<std::size_t>(y0 + kLabel + y) * img.width + x0) * 3]);
  }
  return img;
}

// Runs the mission into `run`: its exit code (0, or 1 for a certificate violation: the run folder
// is complete, so the figure is still drawn), or -1 after a message when it failed.
int run_mission(const Fig61Options& opt, const fs::path& dir, const std::string& run) {
  fs::remove_all(run);  // a stale summary.json must not pass for this run's
  std::vector<std::string> args{"run"};
  if (!opt.scenario.empty()) args.push_back(opt.scenario);
  for (const std::string& a :
       {std::string("--seed"), std::to_string(opt.seed), std::string("--out"), run,
        std::string("--quiet"), std::string("--progress"), std::string("never"),
        std::string("--pushes"), opt.pushes})
    args.push_back(a);
  const std::string log = (dir / "run.log").string();
  const ChildExit ex = wait_child(spawn_self(args, log, {}));
  if ((ex.exit_code != 0 && ex.exit_code != 1) || !fs::exists(run + "/summary.json")) {
    std::fprintf(stderr, "bench fig6.1: the mission failed (exit %d): %s (log: %s)\n", ex.exit_code,
                 last_line(log).c_str(), log.c_str());
    return -1;
  }
  return ex.exit_code;
}

int run_fig61(const Fig61Options& opt) {
  check_range("--seed", opt.seed, 0, std::numeric_limits<std::int64_t>::max());
  const auto [width, height] = parse_size(opt.size);
  // A bad scenario is the user's error: report it before anything runs.
  if (!opt.scenario.empty()) (void)load_scenario(opt.scenario);
  const fs::path dir(opt.out);
  fs::create_directories(dir);
  const std::string run = opt.run.empty() ? (dir / "run").string() : opt.run;
  const int mission = opt.run.empty() ? run_mission(opt, dir, run) : 0;
  if (mission < 0) return 1;

  const RunFacts facts = read_facts(run);
  if (facts.last_step < kPanels - 1) {
    std::fprintf(stderr, "bench fig6.1: the mission ended after %d steps; %d panels need %d\n",
                 facts.last_step, kPanels, kPanels - 1);
    return 1;
  }
  bool evenly = false;
  const std::vector<Panel> panels = pick_panels(facts, evenly);
  if (evenly)
    std::fprintf(stderr,
                 "bench fig6.1: note: the mission has no corridor events; the panels are evenly "
                 "spaced steps\n");

  const fs::path panel_dir = dir / "panels";
  fs::remove_all(panel_dir);
  fs::create_directories(panel_dir);
  std::vector<render::Image> images;
  std::string csv = "panel,phase,step\n";
  std::string table = "panel  phase                 step\n";
  for (int i = 0; i < kPanels; ++i) {
    const Panel& p = panels[static_cast<std::size_t>(i)];
    render::SequenceDef def;
    def.run_dir = run;
    def.out_dir = (panel_dir / ".frame").string();
    def.steps.from = p.step;
    def.steps.to = p.step;
    def.render.width = width;
    def.render.height = height;
    render::render_sequence(def);
    const fs::path png =
        panel_dir / ("panel_" + std::to_string(i + 1) + "_step_" + std::to_string(p.step) + ".png");
    fs::rename(panel_dir / ".frame" / "frame_000000.png", png);
    fs::remove_all(panel_dir / ".frame");
    images.push_back(render::read_png(png.string()));
    csv += std::to_string(i + 1) + "," + p.phase + "," + std::to_string(p.step) + "\n";
    char line[120];
    std::snprintf(line, sizeof line, "%-6d %-21s %d\n", i + 1, p.phase.c_str(), p.step);
    table += line;
  }
  render::write_file((dir / "fig6_1.png").string(),
                     render::encode_png(montage(images, panels), {6, render::PngFilter::Up}));
  {
    std::ofstream f(dir / "fig6_1_steps.csv");
    f << csv;
    if (!f) throw std::runtime_error((dir / "fig6_1_steps.csv").string() + ": cannot write file");
  }
  write_stdout(table + dir.string() + "\n");
  if (mission == 1) {
    std::fprintf(stderr, "bench fig6.1: the mission had a certificate violation (%s)\n",
                 (run + "/violation.json").c_str());
    return 1;
  }
  return 0;
}

}  // namespace

std::function<int()> add_fig61(CLI::App& bench) {
  auto o = std::make_shared<Fig61Options>();
  CLI::App* f = bench.add_subcommand(
      "fig6.1", "Thesis Fig. 6.1: eight snapshots of the 35-robot thesis-dense mission as one PNG");
  f->add_option("--out", o->out, "Output folder")->capture_default_str();
  f->add_option("--seed", o->seed, "Robot placement seed")->capture_default_str();
  f->add_option("--size", o->size, "Panel size WIDTHxHEIGHT")->capture_default_str();
  f->add_option("--pushes", o->pushes, "Pushes per step of the mission, auto | N")
      ->capture_default_str();
  // Tests run a small scenario, or reuse a run folder, instead of the thesis mission; not part of
  // the interface.
  f->add_option("--scenario", o->scenario)->group("");
  f->add_option("--run", o->run)->group("");
  return [o] { return run_fig61(*o); };
}

}  // namespace ripsnav::cli::bench
