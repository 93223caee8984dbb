#include "maps/points_csv.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "maps/input_error.hpp"

namespace ripsnav {
namespace {

// Parses `text` expecting an InputError; returns it for inspection.
InputError parse_error(const std::string& text, const PointsCsvLimits& limits = {}) {
  try {
    parse_points_csv(text, "f.csv", limits);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for: " << text;
  return InputError("", "");
}

void expect_error(const std::string& text, int line, int col, const std::string& what) {
  const InputError e = parse_error(text);
  EXPECT_EQ(e.file, "f.csv") << text;
  EXPECT_EQ(e.line, line) << text;
  EXPECT_EQ(e.col, col) << text;
  EXPECT_EQ(std::string(e.what()), what) << text;
}

TEST(InputErrorTest, FormatsFileLineColumn) {
  EXPECT_STREQ(InputError("a.csv", 3, 7, "expected x").what(), "a.csv:3:7: expected x");
  EXPECT_STREQ(InputError("a.csv", 3, "expected x").what(), "a.csv:3: expected x");
  EXPECT_STREQ(InputError("a.csv", "expected x").what(), "a.csv: expected x");
  EXPECT_STREQ(InputError("--delta", "expected y").what(), "--delta: expected y");
  // A column without a line carries no information and is dropped.
  EXPECT_STREQ(InputError("a.csv", 0, 7, "m").what(), "a.csv: m");
  const InputError e("a.csv", 3, 7, "msg");
  EXPECT_EQ(e.file, "a.csv");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.col, 7);
  EXPECT_EQ(e.message, "msg");
  const std::runtime_error& base = e;  // catchable as a runtime_error
  EXPECT_STREQ(base.what(), "a.csv:3:7: msg");
}

TEST(ParseNumberTest, AcceptsDecimalLiterals) {
  const struct {
    const char* text;
    double value;
  } cases[] = {{"0", 0.0},         {"-0", -0.0},    {"1.5", 1.5},       {"+2", 2.0},
               {" \t3.25 ", 3.25}, {"1e3", 1000.0}, {"-2.5E-1", -0.25}, {".5", 0.5},
               {"5.", 5.0},        {"0.1", 0.1},    {"1e-300", 1e-300}, {"1e-310", 1e-310}};
  for (const auto& c : cases) {
    const ParsedNumber n = parse_number(c.text);
    ASSERT_EQ(n.status, NumberStatus::Ok) << c.text;
    EXPECT_EQ(n.value, c.value) << c.text;
    EXPECT_EQ(std::signbit(n.value), std::signbit(c.value)) << c.text;
  }
}

TEST(ParseNumberTest, RejectsEverythingElse) {
  for (const char* t : {"", "  ", "abc", "1.5.2", "1e", "0x10", "1,2", "2 3", "+-1", "++1", "--1",
                        "1_000", "1f", "e5", "-", "+", "1e+", "0x1p3"}) {
    EXPECT_EQ(parse_number(t).status, NumberStatus::NotANumber) << t;
  }
  for (const char* t : {"nan", "NaN", "-nan", "inf", "-inf", "+inf", "Infinity", "INF"}) {
    EXPECT_EQ(parse_number(t).status, NumberStatus::NotFinite) << t;
  }
  EXPECT_EQ(parse_number("1e400").status, NumberStatus::OutOfRange);
  EXPECT_EQ(parse_number("-1e400").status, NumberStatus::OutOfRange);
  EXPECT_EQ(parse_number("1e-400").status, NumberStatus::OutOfRange);
}

TEST(PointsCsvTest, Parses2D) {
  const PointSet ps = parse_points_csv("x,y\n0,0\n1.5,-2\n10,0.25\n", "f.csv");
  EXPECT_EQ(ps.dim, 2);
  ASSERT_EQ(ps.size(), 3u);
  EXPECT_TRUE(ps.p3.empty());
  EXPECT_EQ(ps.p2[0], Vec2(0, 0));
  EXPECT_EQ(ps.p2[1], Vec2(1.5, -2));
  EXPECT_EQ(ps.p2[2], Vec2(10, 0.25));
}

TEST(PointsCsvTest, Parses3D) {
  const PointSet ps = parse_points_csv("x,y,z\n1,2,3\n-4,5e1,0.5\n", "f.csv");
  EXPECT_EQ(ps.dim, 3);
  ASSERT_EQ(ps.size(), 2u);
  EXPECT_TRUE(ps.p2.empty());
  EXPECT_EQ(ps.p3[0], Vec3(1, 2, 3));
  EXPECT_EQ(ps.p3[1], Vec3(-4, 50, 0.5));
}

TEST(PointsCsvTest, ToleratesWhitespaceCrlfBomBlankLinesAndNoFinalNewline) {
  const std::string text =
      "\xEF\xBB\xBF x ,\ty \r\n"
      "\r\n"
      "  1 , 2\t\r\n"
      "   \n"
      "+3,-4";
  const PointSet ps = parse_points_csv(text, "f.csv");
  EXPECT_EQ(ps.dim, 2);
  ASSERT_EQ(ps.size(), 2u);  // blank lines get no id
  EXPECT_EQ(ps.p2[0], Vec2(1, 2));
  EXPECT_EQ(ps.p2[1], Vec2(3, -4));
}

TEST(PointsCsvTest, BlankLinesBeforeHeaderAreSkipped) {
  const PointSet ps = parse_points_csv("\n\nx,y,z\n1,1,1\n", "f.csv");
  EXPECT_EQ(ps.dim, 3);
  EXPECT_EQ(ps.size(), 1u);
}

TEST(PointsCsvTest, EmptyInput) {
  const std::string what = "f.csv:1: empty file; expected the header 'x,y' (2D) or 'x,y,z' (3D)";
  expect_error("", 1, 0, what);
  expect_error("\n  \n\t\r\n", 1, 0, what);
  expect_error("\xEF\xBB\xBF", 1, 0, what);
}

TEST(PointsCsvTest, BadHeader) {
  expect_error("a,b\n1,2\n", 1, 0,
               "f.csv:1: expected the header 'x,y' (2D) or 'x,y,z' (3D), got 'a,b'");
  expect_error("\n\ny,x\n1,2\n", 3, 0,
               "f.csv:3: expected the header 'x,y' (2D) or 'x,y,z' (3D), got 'y,x'");
  for (const char* h : {"x", "x,y,z,w", "X,Y", "x;y", "x,,y", "1,2", "x,y,", "\"x\",\"y\""}) {
    const InputError e = parse_error(std::string(h) + "\n1,2\n");
    EXPECT_EQ(e.line, 1) << h;
    EXPECT_NE(e.message.find("expected the header"), std::string::npos) << h;
  }
}

TEST(PointsCsvTest, HeaderWithoutRows) {
  expect_error("x,y\n", 2, 0, "f.csv:2: expected at least one data row after the header");
  expect_error("\nx,y,z\n\n\n", 3, 0, "f.csv:3: expected at least one data row after the header");
}

TEST(PointsCsvTest, WrongFieldCount) {
  expect_error("x,y\n1,2\n1\n", 3, 0, "f.csv:3: expected 2 comma-separated fields (x,y), got 1");
  expect_error("x,y\n1,2,3\n", 2, 0, "f.csv:2: expected 2 comma-separated fields (x,y), got 3");
  expect_error("x,y,z\n1,2\n", 2, 0, "f.csv:2: expected 3 comma-separated fields (x,y,z), got 2");
  expect_error("x,y,z\n1,2,3,\n", 2, 0,
               "f.csv:2: expected 3 comma-separated fields (x,y,z), got 4");
}

TEST(PointsCsvTest, NonNumbersWithColumn) {
  expect_error("x,y\n1,2\n3, abc\n", 3, 4, "f.csv:3:4: expected a number for y, got 'abc'");
  expect_error("x,y\n1.5.2,2\n", 2, 1, "f.csv:2:1: expected a number for x, got '1.5.2'");
  expect_error("x,y\n1,\n", 2, 3, "f.csv:2:3: expected a number for y, got ''");
  expect_error("x,y,z\n1,2,  0x10\n", 2, 7, "f.csv:2:7: expected a number for z, got '0x10'");
  expect_error("x,y\n1,2 3\n", 2, 3, "f.csv:2:3: expected a number for y, got '2 3'");
}

TEST(PointsCsvTest, NonFinite) {
  expect_error("x,y\nnan,1\n", 2, 1, "f.csv:2:1: expected a finite number for x, got 'nan'");
  expect_error("x,y\n1,inf\n", 2, 3, "f.csv:2:3: expected a finite number for y, got 'inf'");
  expect_error("x,y,z\n1,2,-Infinity\n", 2, 5,
               "f.csv:2:5: expected a finite number for z, got '-Infinity'");
}

TEST(PointsCsvTest, MagnitudeLimit) {
  expect_error("x,y\n1e400,0\n", 2, 1,
               "f.csv:2:1: expected a number representable as a double for x, got '1e400'");
  expect_error("x,y\n0, 1e-400\n", 2, 4,
               "f.csv:2:4: expected a number representable as a double for y, got '1e-400'");
  expect_error("x,y\n0,-1.5e12\n", 2, 3,
               "f.csv:2:3: expected a number with magnitude at most 1e+12 for y, got '-1.5e12'");
  EXPECT_EQ(parse_points_csv("x,y\n1e12,-1e12\n", "f.csv").p2[0], Vec2(1e12, -1e12));
}

TEST(PointsCsvTest, EchoIsSanitizedAndTruncated) {
  const InputError e = parse_error("x,y\n1,a\x01" + std::string(100, 'b') + "\n");
  EXPECT_EQ(e.message, "expected a number for y, got 'a?" + std::string(38, 'b') + "...'");
}

TEST(PointsCsvTest, LimitsAreConfigurable) {
  const PointsCsvLimits defaults;
  EXPECT_EQ(defaults.max_rows, 10'000'000u);
  EXPECT_EQ(defaults.max_abs_coordinate, 1e12);
  EXPECT_EQ(defaults.max_bytes, std::size_t{1} << 30);

  PointsCsvLimits small;
  small.max_rows = 2;
  EXPECT_EQ(parse_points_csv("x,y\n0,0\n1,1\n", "f.csv", small).size(), 2u);
  InputError e = parse_error("x,y\n0,0\n\n1,1\n2,2\n", small);
  EXPECT_EQ(std::string(e.what()), "f.csv:5: too many data rows; expected at most 2");

  small = {};
  small.max_abs_coordinate = 10;
  e = parse_error("x,y\n10,-10\n10.5,0\n", small);
  EXPECT_EQ(std::string(e.what()),
            "f.csv:3:1: expected a number with magnitude at most 10 for x, got '10.5'");

  small = {};
  small.max_bytes = 8;
  e = parse_error("x,y\n1,2\n3,4\n", small);
  EXPECT_EQ(std::string(e.what()), "f.csv: file too large; expected at most 8 bytes");
}

// Seeded property: %.17g text with random padding parses back to the identical doubles, and ids
// follow the data-row order.
TEST(PointsCsvTest, RoundTripsRandomDoubles) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> coord(-1e6, 1e6);
  std::uniform_int_distribution<int> pad(0, 2);
  const char* pads[] = {"", " ", "\t "};
  for (int dim = 2; dim <= 3; ++dim) {
    std::string text = dim == 2 ? "x,y\n" : "x,y,z\n";
    std::vector<std::array<double, 3>> want;
    for (int i = 0; i < 500; ++i) {
      std::array<double, 3> c{coord(rng), coord(rng), coord(rng)};
      want.push_back(c);
      for (int k = 0; k < dim; ++k) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", c[k]);
        text += std::string(pads[pad(rng)]) + buf + pads[pad(rng)] + (k + 1 < dim ? "," : "\n");
      }
    }
    const PointSet ps = parse_points_csv(text, "f.csv");
    ASSERT_EQ(ps.dim, dim);
    ASSERT_EQ(ps.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      for (int k = 0; k < dim; ++k) {
        const double got = dim == 2 ? ps.p2[i][k] : ps.p3[i][k];
        ASSERT_EQ(got, want[i][k]) << "row " << i;
      }
    }
  }
}

class PointsCsvFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("points_csv_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  std::filesystem::path dir_;
};

TEST_F(PointsCsvFileTest, ReadsFile) {
  const std::string path = write("ok.csv", "x,y\n1,2\n");
  const PointSet ps = read_points_csv(path);
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps.p2[0], Vec2(1, 2));
}

TEST_F(PointsCsvFileTest, ErrorsNameTheFile) {
  const std::string path = write("bad.csv", "x,y\n1,2\nfoo,3\n");
  try {
    read_points_csv(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":3:1: expected a number for x, got 'foo'");
  }
}

TEST_F(PointsCsvFileTest, MissingFile) {
  const std::string path = (dir_ / "nope.csv").string();
  try {
    read_points_csv(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, path);
    EXPECT_EQ(e.line, 0);
    EXPECT_EQ(std::string(e.what()), path + ": cannot open file: No such file or directory");
  }
}

TEST_F(PointsCsvFileTest, DirectoryIsNotAFile) {
  try {
    read_points_csv(dir_.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, dir_.string());
    EXPECT_EQ(e.line, 0);
    EXPECT_NE(e.message.find("Is a directory"), std::string::npos) << e.what();
  }
}

TEST_F(PointsCsvFileTest, EmptyFile) {
  const std::string path = write("empty.csv", "");
  try {
    read_points_csv(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line, 1);
    EXPECT_EQ(e.file, path);
  }
}

TEST_F(PointsCsvFileTest, FileSizeLimitWhileReading) {
  PointsCsvLimits small;
  small.max_bytes = 100;
  std::string text = "x,y\n";
  while (text.size() <= 200000) text += "1,2\n";  // larger than one read chunk
  const std::string path = write("big.csv", text);
  try {
    read_points_csv(path, small);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": file too large; expected at most 100 bytes");
  }
}

}  // namespace
}  // namespace ripsnav
