// A build without Cyclone DDS (-DRIPSNAV_WITH_DDS=OFF): the DDS mode and `ripsnav agent` say so
// in one line, exit 2. With DDS the end-to-end tests are in dds_run_cli_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>

#include "cli_runner.hpp"

namespace ripsnav::test {
namespace {

TEST(NoDdsCli, DdsModeAndAgentNameTheMissingCycloneDds) {
#ifndef RIPSNAV_TEST_WITHOUT_DDS
  GTEST_SKIP() << "built with Cyclone DDS";
#else
  const auto dir = scratch_dir("nodds_cli");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"run", "--robots", "4", "--mode", "dds"},
        std::vector<std::string>{"agent", "--id", "0"}}) {
    const CliResult r = run_cli(dir, args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("built without Cyclone DDS"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.out, "");
  }
  std::filesystem::remove_all(dir);
#endif
}

}  // namespace
}  // namespace ripsnav::test
