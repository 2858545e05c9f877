#include "core/measure/flow_rate_probe.h"

#include "core/measure/flow_rate_drift.h"
#include "core/measure/flow_rate_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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

// Q's standard error is its blocks' batch means (flow_rate_error.h), not std/√n: a flow at 7000
// beads/s for 5 skipped and 8 measured blocks, then at 6800 for 8 more.
TEST(FlowRateProbe, ItsStandardErrorComesFromBatchesOfItsBlocks) {
  measure::FlowRateProbe probe({80, 5, 16}, 1.0);
  std::vector<dem::ExitCrossing> c;
  double t = 0;
  for (int j = 1; j <= 21 * 80; ++j) {
    t += j <= 13 * 80 ? 1 / 7000.0 : 1 / 6800.0;
    c.push_back({t, j, 0.0, 0.0, -50.0});
  }
  probe.add(c);
  const auto r = probe.result();
  ASSERT_EQ(r.blocks.size(), 16u);
  std::vector<double> rates;
  for (const auto& b : r.blocks) rates.push_back(b.rate_beads_per_s);
  EXPECT_DOUBLE_EQ(r.sem_beads_per_s, measure::flow_rate_sem(rates));
  EXPECT_NEAR(r.sem_beads_per_s, 51.89, 0.01);  // as in RunStoreTest, by hand
  EXPECT_GT(r.sem_beads_per_s, 1.5 * r.std_beads_per_s / 4);
}

TEST(FlowRateProbe, RefusesNonsenseSettings) {
  EXPECT_THROW(measure::FlowRateProbe({0, 5, 64}, 1.0), std::invalid_argument);
  EXPECT_THROW(measure::FlowRateProbe({80, -1, 64}, 1.0), std::invalid_argument);
  EXPECT_THROW(measure::FlowRateProbe({80, 5, 0}, 1.0), std::invalid_argument);
}

// A flow still speeding up through its 32 blocks, as the first quick validation's large orifices
// were (docs/validation.md): Q_i rising linearly from 20000 to 30000 beads/s.
TEST(FlowRateDrift, AFlowStillSpeedingUpIsNotSteady) {
  std::vector<double> q;
  for (int i = 0; i < 32; ++i) q.push_back(20000 + 10000 * i / 31.0);
  const auto d = measure::flow_rate_drift(q);
  ASSERT_TRUE(d.has_value());
  // The halves' means are the ramp at blocks 7.5 and 23.5.
  const double early = 20000 + 10000 * 7.5 / 31, late = 20000 + 10000 * 23.5 / 31;
  EXPECT_NEAR(d->early_beads_per_s, early, 1e-9);
  EXPECT_NEAR(d->late_beads_per_s, late, 1e-9);
  EXPECT_NEAR(d->relative, late / early - 1, 1e-12);  // +23.0 %
  EXPECT_FALSE(measure::is_steady(*d));
}

TEST(FlowRateDrift, AFlowSlowingDownIsNotSteadyEither) {
  std::vector<double> q;
  for (int i = 0; i < 16; ++i) q.push_back(i < 8 ? 7000.0 + (i % 2) * 50 : 6000.0 + (i % 2) * 50);
  const auto d = measure::flow_rate_drift(q);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(d->relative, 6025.0 / 7025.0 - 1, 1e-12);  // −14 %
  EXPECT_FALSE(measure::is_steady(*d));
}

TEST(FlowRateDrift, NoiseWithoutATrendIsSteady) {
  // ±5 % about 7000 beads/s, alternating: the halves have the same mean.
  std::vector<double> q;
  for (int i = 0; i < 64; ++i) q.push_back(i % 2 ? 7350.0 : 6650.0);
  const auto d = measure::flow_rate_drift(q);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(d->relative, 0.0, 1e-12);
  EXPECT_TRUE(measure::is_steady(*d));
}

TEST(FlowRateDrift, ALargeDriftWithinItsNoiseIsNotCalledUnsteady) {
  // Eight blocks: 1000, 1400, 1000, 1400, then 1300, 1500, 1300, 1500: +17 % between the halves.
  // Each half's standard error is its spread / √4 (115.5 and 57.7 beads/s: a half of four takes
  // batches of one), so the drift's is √((57.7 / 1200)² + (1400 / 1200 · 115.5 / 1200)²) = 12.2 %:
  // not resolved at 2σ.
  const auto d = measure::flow_rate_drift({1000, 1400, 1000, 1400, 1300, 1500, 1300, 1500});
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(d->relative, 1400.0 / 1200.0 - 1, 1e-12);
  EXPECT_NEAR(d->relative_error, 0.1222, 1e-3);
  EXPECT_TRUE(measure::is_steady(*d));
}

TEST(FlowRateDrift, AnOddBlockCountLeavesTheMiddleOneOut) {
  const auto d = measure::flow_rate_drift({100, 110, 100, 110, 5000, 120, 130, 120, 130});
  ASSERT_TRUE(d.has_value());
  EXPECT_DOUBLE_EQ(d->early_beads_per_s, 105.0);
  EXPECT_DOUBLE_EQ(d->late_beads_per_s, 125.0);
}

TEST(FlowRateDrift, TooFewBlocksOrRatesThatAreNotFiniteGiveNone) {
  EXPECT_FALSE(measure::flow_rate_drift({100, 110, 120, 130, 140, 150, 160}).has_value());
  EXPECT_FALSE(measure::flow_rate_drift({}).has_value());
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(measure::flow_rate_drift({100, 110, 100, 110, 120, inf, 120, 130}).has_value());
  EXPECT_FALSE(measure::flow_rate_drift({0, 0, 0, 0, 100, 100, 100, 100}).has_value());
}
}  // namespace
}  // namespace siloflow
