// RIPSNAV_ASSERT: the default prints the one internal-error line and aborts (death tests); the
// process-wide opt-in throws InternalError with the same text, except inside an OpenMP region.
#include "geometry/assert.hpp"

#include <gtest/gtest.h>

#include <string>
#include <thread>

namespace ripsnav {
namespace {

// Restores the default (abort) when a test that opted in ends.
struct ThrowingScope {
  ThrowingScope() { set_internal_errors_throw(true); }
  ~ThrowingScope() { set_internal_errors_throw(false); }
};

std::string where(int line) { return std::string(__FILE__) + ":" + std::to_string(line); }

// The message InternalError carries, or "" when nothing was thrown.
template <class F>
std::string thrown(F&& f) {
  try {
    f();
  } catch (const InternalError& e) {
    return e.what();
  }
  return "";
}

TEST(Assert, HoldingConditionDoesNothing) {
  int calls = 0;
  RIPSNAV_ASSERT(++calls == 1, "evaluated once");
  EXPECT_EQ(calls, 1);
  const ThrowingScope scope;
  EXPECT_EQ(thrown([] { RIPSNAV_ASSERT(2 > 1, "holds"); }), "");
}

TEST(AssertDeathTest, DefaultPrintsTheLineAndAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  ASSERT_FALSE(internal_errors_throw());
  EXPECT_DEATH(RIPSNAV_ASSERT(1 + 1 == 3, "arithmetic"),
               "^ripsnav: internal error at [^ ]*assert_test\\.cpp:[0-9]+: arithmetic "
               "\\(1 \\+ 1 == 3\\)\n$");
}

TEST(Assert, OptInThrowsInternalErrorWithTheMessage) {
  const ThrowingScope scope;
  ASSERT_TRUE(internal_errors_throw());
  int line = 0;
  const std::string what = thrown([&] {
    line = __LINE__ + 1;
    RIPSNAV_ASSERT(1 + 1 == 3, "arithmetic");
  });
  EXPECT_EQ(what, "internal error at " + where(line) + ": arithmetic (1 + 1 == 3)");
  // A logic_error, so that generic handlers see it.
  EXPECT_THROW(RIPSNAV_ASSERT(false, "x"), std::logic_error);
}

TEST(Assert, OptInIsProcessWide) {
  const ThrowingScope scope;
  std::string what;
  int line = 0;
  std::thread t([&] {
    what = thrown([&] {
      line = __LINE__ + 1;
      RIPSNAV_ASSERT(false, "other thread");
    });
  });
  t.join();
  EXPECT_EQ(what, "internal error at " + where(line) + ": other thread (false)");
}

TEST(AssertDeathTest, OptingOutAbortsAgain) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  { const ThrowingScope scope; }
  EXPECT_FALSE(internal_errors_throw());
  EXPECT_DEATH(RIPSNAV_ASSERT(false, "after opt-out"),
               "^ripsnav: internal error at [^ ]*assert_test\\.cpp:[0-9]+: after opt-out \\(false\\)\n$");
}

TEST(AssertDeathTest, OptInStillAbortsInsideAnOpenMpRegion) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  // One thread: an inactive region is still a region an exception may not leave.
  EXPECT_DEATH(
      {
        set_internal_errors_throw(true);
#pragma omp parallel num_threads(1)
        { RIPSNAV_ASSERT(false, "in a region"); }
      },
      "^ripsnav: internal error at [^ ]*assert_test\\.cpp:[0-9]+: in a region \\(false\\)\n$");
}

}  // namespace
}  // namespace ripsnav
