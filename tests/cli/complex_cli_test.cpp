// End-to-end tests of `ripsnav complex`: runs the built binary and checks its JSON against closed
// forms (equilateral triangle, square, regular tetrahedron), the edges seen in a map (--map) and
// its error contract.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace {

using nlohmann::json;
using P = std::vector<double>;

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

class ComplexCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("complex_cli_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

  // Writes points with %.17g so the program sees exactly these doubles.
  std::string write_points(const std::string& name, const std::vector<P>& pts) {
    std::string text = pts.at(0).size() == 2 ? "x,y\n" : "x,y,z\n";
    for (const P& p : pts) {
      for (std::size_t k = 0; k < p.size(); ++k) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", p[k]);
        text += buf;
        text += k + 1 < p.size() ? "," : "\n";
      }
    }
    return write(name, text);
  }

  // Runs the binary with `args`; `env` entries ("K=V") are added to the environment.
  RunResult run(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
    const ripsnav::test::CliResult r = ripsnav::test::run_cli(dir_, args, env);
    return {r.exit_code, r.out, r.err};
  }

  // Runs and parses stdout, asserting success.
  json run_json(const std::vector<std::string>& args) {
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    // One JSON object on one line.
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    return json::parse(r.out);
  }

  // Bad input: exit 2, nothing on stdout, exactly one stderr line that contains `expect`.
  void expect_input_error(const std::vector<std::string>& args, const std::string& expect) {
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.out, "");
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.back(), '\n');
    EXPECT_NE(r.err.find(expect), std::string::npos)
        << "stderr: " << r.err << "expected: " << expect;
  }

  std::filesystem::path dir_;
};

double dist(const P& a, const P& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(s);
}

P to_p(const json& j) { return j.get<P>(); }

void expect_near_point(const P& got, const P& want, double tol) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < got.size(); ++k) EXPECT_NEAR(got[k], want[k], tol) << "coord " << k;
}

using Simplices = std::vector<std::vector<int>>;

Simplices fence_simplices(const json& out) {
  Simplices s;
  for (const auto& f : out.at("fences")) s.push_back(f.at("simplex").get<std::vector<int>>());
  return s;
}

// The node of a 2D edge fence on the side away from `apex`, at height h over the midpoint.
P outer_edge_node(const P& a, const P& b, const P& apex, double R, double d) {
  const double len = dist(a, b);
  const double h = std::sqrt((R - d) * (R - d) - len * len / 4);
  const P m = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2};
  P n = {-(b[1] - a[1]) / len, (b[0] - a[0]) / len};
  if (n[0] * (apex[0] - m[0]) + n[1] * (apex[1] - m[1]) > 0) n = {-n[0], -n[1]};
  return {m[0] + h * n[0], m[1] + h * n[1]};
}

// ---------------------------------------------------------------- closed forms

TEST_F(ComplexCliTest, EquilateralTriangle) {
  const double s = 6, R = 10, d = 0.5;
  const std::vector<P> pts = {{0, 0}, {s, 0}, {s / 2, s * std::sqrt(3.0) / 2}};
  const json out =
      run_json({"complex", "--points", write_points("tri.csv", pts), "--radius", "10"});
  EXPECT_EQ(out.at("dim").get<int>(), 2);
  EXPECT_EQ(out.at("radius").get<double>(), 10.0);
  EXPECT_EQ(out.at("delta").get<double>(), 0.5);
  EXPECT_FALSE(out.contains("frontier"));
  EXPECT_EQ(out.at("simplices").get<Simplices>(),
            (Simplices{{0}, {1}, {2}, {0, 1}, {0, 2}, {1, 2}, {0, 1, 2}}));
  ASSERT_EQ(fence_simplices(out), (Simplices{{0, 1}, {0, 2}, {1, 2}}));
  const int apex_of[3] = {2, 1, 0};
  for (int f = 0; f < 3; ++f) {
    const auto& fence = out["fences"][f];
    const auto ids = fence["simplex"].get<std::vector<int>>();
    ASSERT_EQ(fence["virtual_nodes"].size(), 1u) << "fence " << f;
    const P node = to_p(fence["virtual_nodes"][0]);
    const P& a = pts[ids[0]];
    const P& b = pts[ids[1]];
    const P& apex = pts[apex_of[f]];
    EXPECT_NEAR(dist(node, a), R - d, 1e-12 * R);
    EXPECT_NEAR(dist(node, b), R - d, 1e-12 * R);
    // Apex height over the midpoint, on the side away from the third vertex.
    const P m = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2};
    EXPECT_NEAR(dist(node, m), std::sqrt((R - d) * (R - d) - s * s / 4), 1e-12 * R);
    EXPECT_LT((node[0] - m[0]) * (apex[0] - m[0]) + (node[1] - m[1]) * (apex[1] - m[1]), 0);
    expect_near_point(node, outer_edge_node(a, b, apex, R, d), 1e-12 * R);
  }
}

TEST_F(ComplexCliTest, DoublesAreWrittenAsRoundTripFloats) {
  const std::vector<P> pts = {{0, 0}, {1, 0}};
  const RunResult r =
      run({"complex", "--points", write_points("p.csv", pts), "--radius", "10", "--delta", "0.1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"radius\":10.0,"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"delta\":0.10000000000000001,"), std::string::npos) << r.out;
  EXPECT_EQ(json::parse(r.out).at("delta").get<double>(), 0.1);
}

TEST_F(ComplexCliTest, SquareWithDiagonals) {
  // a*sqrt(2) <= R: K4, all four triangles; the outer edges are fences, the diagonals are not.
  const double R = 2, d = 0.5;
  const std::vector<P> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const json out = run_json({"complex", "--points", write_points("sq.csv", pts), "--radius", "2"});
  EXPECT_EQ(out.at("simplices").get<Simplices>(), (Simplices{{0},
                                                             {1},
                                                             {2},
                                                             {3},
                                                             {0, 1},
                                                             {0, 2},
                                                             {0, 3},
                                                             {1, 2},
                                                             {1, 3},
                                                             {2, 3},
                                                             {0, 1, 2},
                                                             {0, 1, 3},
                                                             {0, 2, 3},
                                                             {1, 2, 3}}));
  ASSERT_EQ(fence_simplices(out), (Simplices{{0, 1}, {0, 3}, {1, 2}, {2, 3}}));
  const double h = std::sqrt((R - d) * (R - d) - 0.25);  // sqrt(2)
  const std::vector<P> want = {{0.5, -h}, {-h, 0.5}, {1 + h, 0.5}, {0.5, 1 + h}};
  for (int f = 0; f < 4; ++f) {
    ASSERT_EQ(out["fences"][f]["virtual_nodes"].size(), 1u);
    expect_near_point(to_p(out["fences"][f]["virtual_nodes"][0]), want[f], 1e-12);
  }
}

TEST_F(ComplexCliTest, SquareWithoutDiagonalsHasNodesOnBothSidesPositiveFirst) {
  // a*sqrt(2) > R: a 4-cycle without triangles; every edge is a fence with both sides outer.
  const double R = 1.2, d = 0.1;
  const std::vector<P> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const json out = run_json(
      {"complex", "--points", write_points("sq.csv", pts), "--radius", "1.2", "--delta", "0.1"});
  EXPECT_EQ(out.at("simplices").get<Simplices>(),
            (Simplices{{0}, {1}, {2}, {3}, {0, 1}, {0, 3}, {1, 2}, {2, 3}}));
  ASSERT_EQ(fence_simplices(out), (Simplices{{0, 1}, {0, 3}, {1, 2}, {2, 3}}));
  const double h = std::sqrt((R - d) * (R - d) - 0.25);
  // Positive side = left of the directed edge (lower id -> higher id).
  const std::vector<std::array<P, 2>> want = {{P{0.5, h}, P{0.5, -h}},
                                              {P{-h, 0.5}, P{h, 0.5}},
                                              {P{1 - h, 0.5}, P{1 + h, 0.5}},
                                              {P{0.5, 1 - h}, P{0.5, 1 + h}}};
  for (int f = 0; f < 4; ++f) {
    const auto& nodes = out["fences"][f]["virtual_nodes"];
    ASSERT_EQ(nodes.size(), 2u) << "fence " << f;
    expect_near_point(to_p(nodes[0]), want[f][0], 1e-12);
    expect_near_point(to_p(nodes[1]), want[f][1], 1e-12);
  }
}

TEST_F(ComplexCliTest, RegularTetrahedron) {
  const double R = 4, d = 0.5;
  const std::vector<P> pts = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  const json out = run_json({"complex", "--points", write_points("tet.csv", pts), "--radius", "4"});
  EXPECT_EQ(out.at("dim").get<int>(), 3);
  EXPECT_EQ(out.at("simplices").get<Simplices>(), (Simplices{{0},
                                                             {1},
                                                             {2},
                                                             {3},
                                                             {0, 1},
                                                             {0, 2},
                                                             {0, 3},
                                                             {1, 2},
                                                             {1, 3},
                                                             {2, 3},
                                                             {0, 1, 2},
                                                             {0, 1, 3},
                                                             {0, 2, 3},
                                                             {1, 2, 3},
                                                             {0, 1, 2, 3}}));
  const Simplices faces = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  ASSERT_EQ(fence_simplices(out), faces);
  const double side = 2 * std::sqrt(2.0);
  const double rho = side / std::sqrt(3.0);  // circumradius of a face
  const double h = std::sqrt((R - d) * (R - d) - rho * rho);
  for (int f = 0; f < 4; ++f) {
    // Circumcentre = centroid; the tetrahedron is centred at the origin, so the outward normal
    // is the centroid direction.
    P c(3, 0.0);
    for (int v : faces[f]) {
      for (int k = 0; k < 3; ++k) c[k] += pts[v][k] / 3;
    }
    const double len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    const P want = {c[0] + h * c[0] / len, c[1] + h * c[1] / len, c[2] + h * c[2] / len};
    const auto& nodes = out["fences"][f]["virtual_nodes"];
    ASSERT_EQ(nodes.size(), 1u) << "face " << f;
    expect_near_point(to_p(nodes[0]), want, 1e-12 * R);
    for (int v : faces[f]) EXPECT_NEAR(dist(to_p(nodes[0]), pts[v]), R - d, 1e-12 * R);
  }
}

TEST_F(ComplexCliTest, TooWideFaceHasNoVirtualNode) {
  // Equilateral face with side R: circumradius R/sqrt(3) > R - delta = 0.55 R.
  const std::vector<P> pts = {{0, 0, 0}, {10, 0, 0}, {5, 5 * std::sqrt(3.0), 0}};
  const json out = run_json({"complex", "--points", write_points("t.csv", pts), "--radius", "10",
                             "--delta", "4.5", "--goal", "0,0,100"});
  EXPECT_EQ(out.at("simplices").get<Simplices>(),
            (Simplices{{0}, {1}, {2}, {0, 1}, {0, 2}, {1, 2}, {0, 1, 2}}));
  ASSERT_EQ(fence_simplices(out), (Simplices{{0, 1, 2}}));
  EXPECT_TRUE(out["fences"][0]["virtual_nodes"].empty());
  EXPECT_TRUE(out.at("frontier").is_null());
}

TEST_F(ComplexCliTest, SinglePoint) {
  const json out = run_json(
      {"complex", "--points", write("one.csv", "x,y\n3,4\n"), "--radius", "1.5", "--goal", "0,0"});
  EXPECT_EQ(out.at("simplices").get<Simplices>(), (Simplices{{0}}));
  EXPECT_TRUE(out.at("fences").empty());
  EXPECT_TRUE(out.at("frontier").is_null());
}

// ---------------------------------------------------------------- frontier

TEST_F(ComplexCliTest, FrontierIsTheNodeNearestTheGoal) {
  const double s = 6, R = 10, d = 0.5;
  const std::vector<P> pts = {{0, 0}, {s, 0}, {s / 2, s * std::sqrt(3.0) / 2}};
  const std::string file = write_points("tri.csv", pts);
  const struct {
    const char* goal;
    std::vector<int> fence;
    int apex;
  } cases[] = {{"3,-100", {0, 1}, 2}, {"-100,60", {0, 2}, 1}, {"100,60", {1, 2}, 0}};
  for (const auto& c : cases) {
    const json out = run_json({"complex", "--points", file, "--radius", "10", "--goal", c.goal});
    const json& fr = out.at("frontier");
    ASSERT_TRUE(fr.is_object()) << c.goal;
    EXPECT_EQ(fr.at("simplex").get<std::vector<int>>(), c.fence) << c.goal;
    const P want = outer_edge_node(pts[c.fence[0]], pts[c.fence[1]], pts[c.apex], R, d);
    expect_near_point(to_p(fr.at("node")), want, 1e-12 * R);
    // The same bits as the node listed under its fence.
    bool listed = false;
    for (const auto& f : out["fences"]) {
      if (f["simplex"] == fr["simplex"]) listed = f["virtual_nodes"][0] == fr["node"];
    }
    EXPECT_TRUE(listed) << c.goal;
  }
}

TEST_F(ComplexCliTest, FrontierIn3D) {
  const std::vector<P> pts = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  // Far along the centroid direction of face {1,2,3} (= away from vertex 0).
  const json out = run_json({"complex", "--points", write_points("tet.csv", pts), "--radius", "4",
                             "--goal", "-100,-100,-100"});
  EXPECT_EQ(out.at("frontier").at("simplex").get<std::vector<int>>(), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(out["frontier"]["node"], out["fences"][3]["virtual_nodes"][0]);
}

TEST_F(ComplexCliTest, FrontierTieGoesToTheSmallerSimplex) {
  // Two disconnected unit edges, mirror images through x = 0; the goal lies on the mirror line.
  const std::vector<P> pts = {{-101, 0}, {-100, 0}, {100, 0}, {101, 0}};
  const json out = run_json({"complex", "--points", write_points("m.csv", pts), "--radius", "1.2",
                             "--delta", "0.1", "--goal", "0,50"});
  ASSERT_EQ(fence_simplices(out), (Simplices{{0, 1}, {2, 3}}));
  const P a = to_p(out["fences"][0]["virtual_nodes"][0]);
  const P b = to_p(out["fences"][1]["virtual_nodes"][0]);
  ASSERT_EQ(a[0], -b[0]) << "precondition: exact mirror images";
  ASSERT_EQ(a[1], b[1]) << "precondition: exact mirror images";
  EXPECT_EQ(out["frontier"]["simplex"].get<std::vector<int>>(), (std::vector<int>{0, 1}));
  EXPECT_EQ(to_p(out["frontier"]["node"]), a);
}

TEST_F(ComplexCliTest, FrontierTieBetweenSidesGoesToTheNegativeSide) {
  // CandidateKey orders side ascending: Negative (-1) before Positive (+1).
  const std::vector<P> pts = {{-1, 0}, {1, 0}};
  const json out = run_json(
      {"complex", "--points", write_points("e.csv", pts), "--radius", "3", "--goal", "7,0"});
  const auto& nodes = out["fences"][0]["virtual_nodes"];
  ASSERT_EQ(nodes.size(), 2u);
  const P pos = to_p(nodes[0]), neg = to_p(nodes[1]);
  EXPECT_GT(pos[1], 0);  // positive side = left of (-1,0) -> (1,0)
  ASSERT_EQ(pos[0], neg[0]) << "precondition: exact mirror images";
  ASSERT_EQ(pos[1], -neg[1]) << "precondition: exact mirror images";
  EXPECT_EQ(to_p(out["frontier"]["node"]), neg);
}

// Seeded property: the frontier is a listed node with the minimal (distance, simplex); the
// distance is computed exactly as the program does (coordinate order, then sqrt).
TEST_F(ComplexCliTest, FrontierMinimisesDistanceOnRandomSets) {
  std::mt19937_64 rng(7);
  for (int dim = 2; dim <= 3; ++dim) {
    for (int trial = 0; trial < 5; ++trial) {
      std::uniform_real_distribution<double> u(0, 20);
      std::vector<P> pts(40, P(dim));
      for (auto& p : pts) {
        for (auto& x : p) x = u(rng);
      }
      P goal(dim);
      std::string goal_text;
      for (int k = 0; k < dim; ++k) {
        goal[k] = u(rng) * 3 - 20;
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", goal[k]);
        goal_text += (k ? "," : "") + std::string(buf);
      }
      const json out = run_json({"complex", "--points", write_points("r.csv", pts), "--radius", "6",
                                 "--goal", goal_text});
      double best = INFINITY;
      std::vector<int> best_simplex;
      for (const auto& f : out["fences"]) {
        for (const auto& n : f["virtual_nodes"]) {
          const double dd = dist(to_p(n), goal);
          const auto s = f["simplex"].get<std::vector<int>>();
          if (dd < best || (dd == best && s < best_simplex)) {
            best = dd;
            best_simplex = s;
          }
        }
      }
      ASSERT_FALSE(best_simplex.empty()) << "random set without virtual nodes";
      const json& fr = out["frontier"];
      EXPECT_EQ(fr["simplex"].get<std::vector<int>>(), best_simplex);
      EXPECT_EQ(dist(to_p(fr["node"]), goal), best);
    }
  }
}

// ---------------------------------------------------------------- structure of the output

// Seeded property: simplices sorted by size then lexicographically, ids ascending, and equal to
// the brute-force cliques (pairs decided in doubles, away from the boundary |d - R| < 1e-9).
TEST_F(ComplexCliTest, SimplicesMatchBruteForceCliques) {
  std::mt19937_64 rng(11);
  const double R = 5;
  for (int dim = 2; dim <= 3; ++dim) {
    std::uniform_real_distribution<double> u(0, 15);
    std::vector<P> pts(35, P(dim));
    for (auto& p : pts) {
      for (auto& x : p) x = u(rng);
    }
    const json out = run_json({"complex", "--points", write_points("r.csv", pts), "--radius", "5"});
    const auto got = out.at("simplices").get<Simplices>();
    const int n = static_cast<int>(pts.size());
    auto near = [&](int i, int j) {
      const double dd = dist(pts[i], pts[j]);
      EXPECT_GT(std::fabs(dd - R), 1e-9) << "random set too close to the boundary";
      return dd <= R;
    };
    Simplices want;
    for (int i = 0; i < n; ++i) want.push_back({i});
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (near(i, j)) want.push_back({i, j});
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        for (int k = j + 1; k < n; ++k)
          if (near(i, j) && near(i, k) && near(j, k)) want.push_back({i, j, k});
    if (dim == 3) {
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
          for (int k = j + 1; k < n; ++k)
            for (int l = k + 1; l < n; ++l)
              if (near(i, j) && near(i, k) && near(j, k) && near(i, l) && near(j, l) && near(k, l))
                want.push_back({i, j, k, l});
    }
    EXPECT_GT(want.size(), static_cast<std::size_t>(3 * n)) << "too sparse to be meaningful";
    EXPECT_EQ(got, want) << "dim " << dim;
  }
}

TEST_F(ComplexCliTest, OutputIsIdenticalAtAnyThreadCount) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 200);
  std::vector<P> pts(3000, P(2));
  for (auto& p : pts) {
    for (auto& x : p) x = u(rng);
  }
  const std::vector<std::string> args = {
      "complex", "--points", write_points("r.csv", pts), "--radius", "6", "--goal", "-5,100"};
  const RunResult one = run(args, {"OMP_NUM_THREADS=1"});
  const RunResult two = run(args, {"OMP_NUM_THREADS=2"});
  const RunResult four = run(args, {"OMP_NUM_THREADS=4"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_GT(json::parse(one.out).at("fences").size(), 10u);
  EXPECT_EQ(one.out, two.out);
  EXPECT_EQ(one.out, four.out);
}

TEST_F(ComplexCliTest, Version) {
  const RunResult r = run({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.err, "");
  ASSERT_GT(r.out.size(), 1u);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

// ---------------------------------------------------------------- bad input

TEST_F(ComplexCliTest, BadPointFiles) {
  const std::string missing = (dir_ / "missing.csv").string();
  expect_input_error({"complex", "--points", missing, "--radius", "10"},
                     missing + ": cannot open file");
  const struct {
    const char* name;
    const char* text;
    const char* where;  // ":LINE:" or ":LINE:COL:" after the path
    const char* what;
  } cases[] = {
      {"empty.csv", "", ":1: ", "empty file"},
      {"blank.csv", "\n \n", ":1: ", "empty file"},
      {"header.csv", "x,q\n1,2\n", ":1: ", "expected the header"},
      {"header4.csv", "x,y,z,w\n1,2,3,4\n", ":1: ", "expected the header"},
      {"norows.csv", "x,y\n", ":2: ", "expected at least one data row"},
      {"few.csv", "x,y\n1,2\n3\n", ":3: ", "expected 2 comma-separated fields"},
      {"many.csv", "x,y,z\n1,2,3\n1,2,3,4\n", ":3: ", "expected 3 comma-separated fields"},
      {"nonnum.csv", "x,y\n1,2\n3,4\n5,six\n", ":4:3: ", "expected a number for y"},
      {"partial.csv", "x,y\n1.5x,2\n", ":2:1: ", "expected a number for x"},
      {"nan.csv", "x,y\n1,2\nNaN,4\n", ":3:1: ", "expected a finite number for x"},
      {"inf.csv", "x,y,z\n1,2,-inf\n", ":2:5: ", "expected a finite number for z"},
      {"huge.csv", "x,y\n1e13,0\n", ":2:1: ", "expected a number with magnitude at most"},
  };
  for (const auto& c : cases) {
    const std::string path = write(c.name, c.text);
    expect_input_error({"complex", "--points", path, "--radius", "10"}, path + c.where + c.what);
  }
}

TEST_F(ComplexCliTest, BadRadius) {
  const std::string file = write("p.csv", "x,y\n0,0\n");
  for (const char* r : {"0", "-1", "-0", "abc", "nan", "inf", "1e400", "10m", " "}) {
    expect_input_error({"complex", "--points", file, std::string("--radius=") + r},
                       std::string("--radius: expected a finite number > 0, got '") + r + "'");
  }
}

TEST_F(ComplexCliTest, BadDelta) {
  const std::string file = write("p.csv", "x,y\n0,0\n");
  for (const char* d : {"0", "-0.1", "5", "6", "abc", "nan", "inf"}) {
    expect_input_error(
        {"complex", "--points", file, "--radius", "10", std::string("--delta=") + d},
        std::string("--delta: expected a number in (0, R/2) = (0, 5.0), got '") + d + "'");
  }
  // The default 0.5 is out of range for R <= 1.
  expect_input_error({"complex", "--points", file, "--radius", "1"},
                     "--delta: expected a number in (0, R/2) = (0, 0.5), got '0.5' (the default");
  // Just inside the range is accepted.
  EXPECT_EQ(run({"complex", "--points", file, "--radius", "10", "--delta", "4.999"}).exit_code, 0);
}

TEST_F(ComplexCliTest, BadGoal) {
  const std::string f2 = write("p2.csv", "x,y\n0,0\n");
  const std::string f3 = write("p3.csv", "x,y,z\n0,0,0\n");
  expect_input_error(
      {"complex", "--points", f2, "--radius", "10", "--goal", "1,2,3"},
      "--goal: expected 2 comma-separated numbers X,Y (" + f2 + " is 2D), got '1,2,3'");
  expect_input_error(
      {"complex", "--points", f3, "--radius", "10", "--goal", "1,2"},
      "--goal: expected 3 comma-separated numbers X,Y,Z (" + f3 + " is 3D), got '1,2'");
  expect_input_error({"complex", "--points", f2, "--radius", "10", "--goal", "1"},
                     "--goal: expected 2 comma-separated numbers");
  expect_input_error({"complex", "--points", f2, "--radius", "10", "--goal=1,abc"},
                     "--goal: expected a finite number for Y, got 'abc'");
  expect_input_error({"complex", "--points", f3, "--radius", "10", "--goal=nan,0,0"},
                     "--goal: expected a finite number for X, got 'nan'");
  // Negative coordinates are values, not options.
  EXPECT_EQ(run({"complex", "--points", f2, "--radius", "10", "--goal", "-1,-2"}).exit_code, 0);
}

TEST_F(ComplexCliTest, CommandLineErrors) {
  const std::string file = write("p.csv", "x,y\n0,0\n");
  expect_input_error({}, "ripsnav: expected a subcommand (");
  expect_input_error({"bogus"}, "ripsnav: ");
  expect_input_error({"complex", "--radius", "10"}, "ripsnav: --points is required");
  expect_input_error({"complex", "--points", file}, "ripsnav: --radius is required");
  expect_input_error({"complex", "--points", file, "--radius", "10", "--nope"}, "ripsnav: ");
  expect_input_error({"complex", "--points", file, "--radius", "10", "extra"}, "ripsnav: ");
  expect_input_error({"complex", "--points", file, "--radius"}, "ripsnav: --radius");
  expect_input_error({"complex", "--points", file, "--radius="}, "ripsnav: --radius");
}

// ---------------------------------------------------------------- --map: communication and sensing

using Edges = std::vector<std::array<int, 2>>;

// A 10 x 10 MovingAI map (cells of 1, lower-left corner at the origin); with `wall` the column
// x in [5, 6] is blocked for y in [2, 8].
std::string wall_map(bool wall) {
  std::string text = "type octile\nheight 10\nwidth 10\nmap\n";
  for (int row = 0; row < 10; ++row)
    text += wall && row >= 2 && row <= 7 ? ".....@....\n" : "..........\n";
  return text;
}

const std::string kCube = std::string(RIPSNAV_TEST_DATA) + "/mesh3d/Cube.off";

TEST_F(ComplexCliTest, WallBlocksSightButNotCommunication) {
  const std::string pts = write_points("p.csv", {{2.5, 5}, {8.5, 5}});
  const json walled = run_json({"complex", "--points", pts, "--radius", "10", "--map",
                                write("wall.map", wall_map(true)), "--body-radius", "0.5"});
  EXPECT_EQ(walled.at("body_radius").get<double>(), 0.5);
  EXPECT_EQ(walled.at("communication_edges").get<Edges>(), (Edges{{0, 1}}));
  EXPECT_EQ(walled.at("sensing_edges").get<Edges>(), Edges{});
  const json open = run_json({"complex", "--points", pts, "--radius", "10", "--map",
                              write("open.map", wall_map(false)), "--body-radius", "0.5"});
  EXPECT_EQ(open.at("sensing_edges").get<Edges>(), (Edges{{0, 1}}));
  // Out of range: no communication edge, so no sensing edge either.
  const json far = run_json({"complex", "--points", pts, "--radius", "5.5", "--delta", "1", "--map",
                             write("open2.map", wall_map(false)), "--body-radius", "0.5"});
  EXPECT_EQ(far.at("communication_edges").get<Edges>(), Edges{});
  EXPECT_EQ(far.at("sensing_edges").get<Edges>(), Edges{});
}

TEST_F(ComplexCliTest, ThirdRobotsBodyOccludesAPair) {
  const std::string map = write("open.map", wall_map(false));
  // Robot 1 sits 0.4 off the segment from robot 0 to robot 2.
  const std::string pts = write_points("p.csv", {{1, 1}, {5, 1.4}, {9, 1}});
  const json big = run_json(
      {"complex", "--points", pts, "--radius", "10", "--map", map, "--body-radius", "0.5"});
  EXPECT_EQ(big.at("communication_edges").get<Edges>(), (Edges{{0, 1}, {0, 2}, {1, 2}}));
  EXPECT_EQ(big.at("sensing_edges").get<Edges>(), (Edges{{0, 1}, {1, 2}}));
  // A body of radius 0.4 exactly touches the segment (closed bodies block); 0.3 clears it.
  const json touch = run_json(
      {"complex", "--points", pts, "--radius", "10", "--map", map, "--body-radius", "0.4"});
  EXPECT_EQ(touch.at("sensing_edges").get<Edges>(), (Edges{{0, 1}, {1, 2}}));
  const json small = run_json(
      {"complex", "--points", pts, "--radius", "10", "--map", map, "--body-radius", "0.3"});
  EXPECT_EQ(small.at("sensing_edges").get<Edges>(), (Edges{{0, 1}, {0, 2}, {1, 2}}));
}

TEST_F(ComplexCliTest, WallAndBodiesTogether) {
  // 0, 1 on either side of the wall; 2, 3, 4 in a row below it (3 between 2 and 4).
  const std::string pts = write_points("p.csv", {{2.5, 5}, {8.5, 5}, {1, 1}, {5, 1}, {9, 1}});
  const json out = run_json({"complex", "--points", pts, "--radius", "10", "--map",
                             write("wall.map", wall_map(true)), "--body-radius", "0.5"});
  EXPECT_EQ(
      out.at("communication_edges").get<Edges>(),
      (Edges{{0, 1}, {0, 2}, {0, 3}, {0, 4}, {1, 2}, {1, 3}, {1, 4}, {2, 3}, {2, 4}, {3, 4}}));
  EXPECT_EQ(out.at("sensing_edges").get<Edges>(), (Edges{{0, 2}, {0, 3}, {1, 4}, {2, 3}, {3, 4}}));
}

TEST_F(ComplexCliTest, MapKeepsTheRestOfTheOutput) {
  const std::vector<P> pts = {{0, 0}, {6, 0}, {3, 5}};
  const std::string file = write_points("p.csv", pts);
  const std::vector<std::string> base = {"complex", "--points", file,  "--radius",
                                         "10",      "--goal",   "3,40"};
  json plain = run_json(base);
  std::vector<std::string> with_map = base;
  for (const char* a : {"--map", "thesis-free", "--body-radius", "1"}) with_map.push_back(a);
  json mapped = run_json(with_map);
  EXPECT_EQ(mapped.at("communication_edges").get<Edges>(), (Edges{{0, 1}, {0, 2}, {1, 2}}));
  EXPECT_EQ(mapped.at("sensing_edges").get<Edges>(), (Edges{{0, 1}, {0, 2}, {1, 2}}));
  for (const char* k : {"body_radius", "communication_edges", "sensing_edges"}) {
    EXPECT_FALSE(plain.contains(k)) << k;
    mapped.erase(k);
  }
  EXPECT_EQ(mapped, plain);
}

TEST_F(ComplexCliTest, BuiltinMapWithSeed) {
  // Near the start of thesis-dense (clear within 20 of the origin), and its 3D counterpart.
  const std::string pts = write_points("p.csv", {{0, 0}, {8, 0}, {4, 6}, {-5, -5}, {15, 3}});
  const json a = run_json({"complex", "--points", pts, "--radius", "10", "--map", "thesis-dense",
                           "--map-seed", "3", "--body-radius", "1"});
  const Edges comm = a.at("communication_edges").get<Edges>();
  const Edges seen = a.at("sensing_edges").get<Edges>();
  EXPECT_EQ(comm, (Edges{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 4}}));
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  for (const auto& e : seen) {
    EXPECT_LT(e[0], e[1]);
    EXPECT_NE(std::find(comm.begin(), comm.end(), e), comm.end());
  }
  EXPECT_EQ(seen, comm);  // nothing in the way near the start
  const json b = run_json({"complex", "--points", write_points("q.csv", {{0, 0, 0}, {5, 5, 5}}),
                           "--radius", "10", "--map", "3d-window", "--body-radius", "1"});
  EXPECT_EQ(b.at("sensing_edges").get<Edges>(), (Edges{{0, 1}}));
}

TEST_F(ComplexCliTest, MeshMapIn3D) {
  // The unit cube at the origin (bounds: its box plus 25%); 0-1 through the cube, 2-3 above it.
  const std::string pts =
      write_points("p.csv", {{-0.7, 0, 0}, {0.7, 0, 0}, {-0.7, 0.7, 0}, {0.7, 0.7, 0}});
  const json out = run_json({"complex", "--points", pts, "--radius", "2", "--delta", "0.2", "--map",
                             kCube, "--body-radius", "0.05"});
  EXPECT_EQ(out.at("dim").get<int>(), 3);
  EXPECT_EQ(out.at("communication_edges").get<Edges>(),
            (Edges{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}));
  EXPECT_EQ(out.at("sensing_edges").get<Edges>(), (Edges{{0, 2}, {1, 3}, {2, 3}}));
}

TEST_F(ComplexCliTest, OctoMapFile) {
  // geb079.bt: two robots 0.3 m apart in the observed corridor; unknown space is obstacle.
  const std::string pts = write_points("p.csv", {{-5, 0, 1}, {-5, 0.3, 1}});
  const RunResult r =
      run({"complex", "--points", pts, "--radius", "1", "--delta", "0.15", "--map",
           std::string(RIPSNAV_TEST_DATA) + "/octomap/geb079.bt", "--body-radius", "0.1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json out = json::parse(r.out);
  EXPECT_EQ(out.at("sensing_edges").get<Edges>(), (Edges{{0, 1}}));
  // The loader's warning (most of the box unknown) goes to stderr.
  EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
}

TEST_F(ComplexCliTest, MapErrors) {
  const std::string pts = write_points("p.csv", {{2.5, 5}, {8.5, 5}});
  const std::string map = write("wall.map", wall_map(true));
  const std::vector<std::string> base = {"complex", "--points", pts, "--radius", "10"};
  auto with = [&](std::initializer_list<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra);
    return a;
  };
  for (const std::string bad : {"0", "-1", "abc", "nan", "inf", ""})
    expect_input_error(with({"--map", map, "--body-radius", bad}),
                       "--body-radius: expected a finite number > 0, got '" + bad + "'");
  expect_input_error(with({"--body-radius", "1"}), "--body-radius: applies only with --map");
  expect_input_error(with({"--map-seed", "2"}), "--map-seed: applies only with --map");
  expect_input_error(with({"--map", map}),
                     "--map: needs --body-radius r (the robots' body radius, > 0)");
  expect_input_error(with({"--map", map, "--map-seed", "2", "--body-radius", "1"}),
                     "--map-seed: only built-in maps have a seed; '" + map + "' is a map file");
  expect_input_error(with({"--map", "thesis-denser", "--body-radius", "1"}),
                     "--map: expected a built-in map (thesis-free, ");
  expect_input_error(with({"--map", (dir_ / "none.map").string(), "--body-radius", "1"}),
                     (dir_ / "none.map").string() + ": cannot open file");
  expect_input_error(with({"--map", "3d-window", "--body-radius", "1"}),
                     "--map: built-in '3d-window' is a 3D map, but " + pts + " holds 2D points");
  expect_input_error(with({"--map", kCube, "--body-radius", "1"}),
                     "--map: '" + kCube + "' (mesh) is a 3D map, but " + pts + " holds 2D points");
  // A robot inside the wall, or outside the map's bounds.
  const std::string inside = write_points("in.csv", {{2.5, 5}, {5.5, 5}});
  expect_input_error(
      {"complex", "--points", inside, "--radius", "10", "--map", map, "--body-radius", "0.5"},
      inside + ": robot 1 at (5.5, 5) is not in the free space of --map '" + map + "'");
  const std::string outside = write_points("out.csv", {{2.5, 5}, {-1, 5}});
  expect_input_error(
      {"complex", "--points", outside, "--radius", "10", "--map", map, "--body-radius", "0.5"},
      outside + ": robot 1 at (-1, 5) is not in the free space");
}

}  // namespace
