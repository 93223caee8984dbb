// LocalSensor::sense, the batch every agent stage asks (agent.hpp): answers in order, exactly the
// single queries, and an if_prev query only when the previous one held.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "coordination/decentralized/agent.hpp"

namespace ripsnav {
namespace {

// Answers from x of the first point: body fits for x < 5, swept for x < 3, sight for x < 4;
// records each call as "<kind><x>".
class FakeSensor final : public LocalSensor<2> {
 public:
  Vec<2> self() const override { return Vec<2>::Zero(); }
  bool body_fits(const Vec<2>& p) const override { return log("b", p, p[0] < 5); }
  bool swept_clear(const Vec<2>& a, const Vec<2>&) const override { return log("w", a, a[0] < 3); }
  bool sight_clear(const Vec<2>& a, const Vec<2>&) const override { return log("s", a, a[0] < 4); }
  mutable std::vector<std::string> calls;

 private:
  bool log(const char* k, const Vec<2>& p, bool v) const {
    calls.push_back(k + std::to_string(static_cast<int>(p[0])));
    return v;
  }
};

SenseQuery<2> q(SenseKind k, double x, bool if_prev = false) {
  return SenseQuery<2>{k, Vec<2>(x, 0), Vec<2>(x, 1), if_prev};
}

TEST(AgentSense, BatchAnswersInOrderAndSkipsIfPrevAfterAFalse) {
  FakeSensor s;
  const std::vector<SenseQuery<2>> qs = {
      q(SenseKind::SightClear, 1), q(SenseKind::SweptClear, 1, true),  // sight holds: asked
      q(SenseKind::SightClear, 4), q(SenseKind::SweptClear, 4, true),  // sight fails: skipped
      q(SenseKind::BodyFits, 4),   q(SenseKind::SweptClear, 4, true),  // fits, swept fails
      q(SenseKind::BodyFits, 6),   q(SenseKind::SweptClear, 2, true),  // does not fit: skipped
  };
  std::vector<std::uint8_t> out = {9, 9};  // replaced, not appended to
  s.sense(qs, out);
  EXPECT_EQ(out, (std::vector<std::uint8_t>{1, 1, 0, 0, 1, 0, 0, 0}));
  EXPECT_EQ(s.calls, (std::vector<std::string>{"s1", "w1", "s4", "b4", "w4", "b6"}));
  s.sense({}, out);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace ripsnav
