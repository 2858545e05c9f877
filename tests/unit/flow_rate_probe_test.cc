#include "core/measure/flow_rate_probe.h"

#include <gtest/gtest.h>

#include <cmath>

namespace siloflow {
namespace {

std::vector<dem::ExitCrossing> steady_crossings(int count, double rate) {
  std::vector<dem::ExitCrossing> c;
  for (int j = 1; j <= count; ++j) c.push_back({j / rate, j, 0.0, 0.0, -50.0});
  return c;
}

TEST(FlowRateProbe, SteadyFlowGivesItsRateInBeadsAndGrams) {
  measure::FlowRateProbe probe({80, 5, 64}, 3.937e-3);
  const auto completed = probe.add(steady_crossings(400 + 64 * 80, 7000.0));
  EXPECT_EQ(completed.size(), 64u);
  EXPECT_TRUE(probe.complete());
  const auto r = probe.result();
  EXPECT_NEAR(r.mean_beads_per_s, 7000.0, 1e-6);
  EXPECT_NEAR(r.std_beads_per_s, 0.0, 1e-6);
  EXPECT_NEAR(r.mass_g_per_s, 7000.0 * 3.937e-3, 1e-9);
  // The first measured block starts at the 400th crossing, as the peers' windows do.
  EXPECT_NEAR(r.blocks.front().t_start_s, 400 / 7000.0, 1e-12);
}

TEST(FlowRateProbe, BlocksFollowTheCountingRuleAndSkipTheTransient) {
  measure::FlowRateProbe probe({2, 1, 2}, 1.0);
  // Crossing times 0.1 .. 0.6 s: blocks (0, 0.2], (0.2, 0.4], (0.4, 0.6]; the first is skipped.
  probe.add({{0.1, 1, 0, 0, -1}, {0.2, 2, 0, 0, -1}, {0.3, 3, 0, 0, -1}});
  EXPECT_FALSE(probe.complete());
  ASSERT_TRUE(probe.current_rate_beads_per_s().has_value());
  EXPECT_DOUBLE_EQ(*probe.current_rate_beads_per_s(), 10.0);  // 2 beads in 0.2 s
  probe.add({{0.4, 4, 0, 0, -1}, {0.5, 5, 0, 0, -1}, {0.7, 6, 0, 0, -1}});
  const auto r = probe.result();
  ASSERT_EQ(r.blocks.size(), 2u);
  EXPECT_DOUBLE_EQ(r.blocks[0].rate_beads_per_s, 2 / (0.4 - 0.2));
  EXPECT_DOUBLE_EQ(r.blocks[1].rate_beads_per_s, 2 / (0.7 - 0.4));
  EXPECT_NEAR(r.mean_beads_per_s, (10.0 + 20.0 / 3.0) / 2.0, 1e-12);
  EXPECT_NEAR(r.std_beads_per_s, std::sqrt(2.0) * (10.0 - 20.0 / 3.0) / 2.0, 1e-12);
  EXPECT_TRUE(r.complete);
}

TEST(FlowRateProbe, RefusesNonsenseSettings) {
  EXPECT_THROW(measure::FlowRateProbe({0, 5, 64}, 1.0), std::invalid_argument);
  EXPECT_THROW(measure::FlowRateProbe({80, -1, 64}, 1.0), std::invalid_argument);
  EXPECT_THROW(measure::FlowRateProbe({80, 5, 0}, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace siloflow
