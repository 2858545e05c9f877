// The same seed gives bitwise-identical trajectories with 1, 2 or more threads (a result must
// never depend on how many cores ran it, nor on where their ranges of beads end), and whether the
// steps are taken in one call or one by one (inside a call each pass over the beads finishes a step
// and starts the next).
#include <gtest/gtest.h>

#include <cstring>

#include "core/dem/lattice_fill.h"
#include "core/dem/simulation.h"
#include "tests/unit/test_beads.h"

namespace siloflow {
namespace {

struct Outcome {
  std::vector<dem::BeadState> beads;
  std::vector<dem::ExitCrossing> crossings;
};

// settle_steps with the orifice closed, then flow_steps with it open, in calls of chunk_steps.
Outcome run(const dem::SimulationConfig& config, std::int64_t bead_count, std::uint64_t fill_seed,
            int threads, std::int64_t settle_steps, std::int64_t flow_steps,
            std::int64_t chunk_steps) {
  dem::FillSpec fill;
  fill.bead_count = bead_count;
  fill.seed = fill_seed;
  dem::Simulation sim(config, dem::hexagonal_fill(config, fill), threads);
  sim.advance(settle_steps);
  sim.set_orifice_open(true);
  Outcome out;
  for (std::int64_t done = 0; done < flow_steps; done += chunk_steps) {
    sim.advance(chunk_steps);
    const auto c = sim.take_crossings();
    out.crossings.insert(out.crossings.end(), c.begin(), c.end());
  }
  out.beads = sim.beads();
  return out;
}

Outcome discharge(int threads, std::int64_t chunk_steps = 3000) {
  return run(testing::small_reinjecting_hopper(7), 700, 7, threads, 6000, 18000, chunk_steps);
}

void expect_same_beads(const Outcome& one, const Outcome& two) {
  ASSERT_EQ(one.beads.size(), two.beads.size());
  EXPECT_EQ(0, std::memcmp(one.beads.data(), two.beads.data(),
                           one.beads.size() * sizeof(dem::BeadState)));
}

void expect_identical(const Outcome& one, const Outcome& two) {
  expect_same_beads(one, two);
  ASSERT_GT(one.crossings.size(), 0u) << "the test should exercise crossings and reinjection";
  ASSERT_EQ(one.crossings.size(), two.crossings.size());
  EXPECT_EQ(0, std::memcmp(one.crossings.data(), two.crossings.data(),
                           one.crossings.size() * sizeof(dem::ExitCrossing)));
}

TEST(Determinism, OneAndTwoThreadsGiveBitwiseIdenticalStates) {
  expect_identical(discharge(1), discharge(2));
}

TEST(Determinism, StepsInOneCallOrOneByOneGiveBitwiseIdenticalStates) {
  expect_identical(discharge(2), discharge(2, 1));
}

// A bed of several sweep chunks per thread (6000 beads), whose pair loads go round their rings
// and cross from one thread's range to the next: a load overwritten too early, or read before it
// is written, would make the thread counts and the ways of stepping disagree.
Outcome wide_bed(int threads, std::int64_t chunk_steps) {
  dem::SimulationConfig config;
  config.silo.width_cm = 10.0;
  config.silo.orifice_radius_cm = 1.0;
  return run(config, 6000, 3, threads, 200, 200, chunk_steps);
}

TEST(Determinism, AWideBedGivesTheSameStateWithOneAndTwoThreadsAndStepByStep) {
  const Outcome one = wide_bed(1, 200);
  expect_same_beads(one, wide_bed(2, 200));
  expect_same_beads(one, wide_bed(2, 1));
}

// Ranges narrower than a row of the packing (six threads on 150 beads in a 3 cm silo, some 30
// beads a row), so that a thread's head holds partners of pairs from two threads back and its tail
// reaches two threads ahead; and ranges that follow the threads' measured speeds, which six
// threads on fewer cores make uneven and changing.
TEST(Determinism, ThreadsOfLessThanARowEachGiveTheStateOfOne) {
  const dem::SimulationConfig config = testing::small_reinjecting_hopper(7);
  const Outcome one = run(config, 150, 7, 1, 3000, 3000, 1000);
  expect_same_beads(one, run(config, 150, 7, 6, 3000, 3000, 1000));
}

}  // namespace
}  // namespace siloflow
