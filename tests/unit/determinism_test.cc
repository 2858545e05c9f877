// The same seed gives bitwise-identical trajectories with 1 and 2 threads (a result must never
// depend on how many cores ran it), and whether the steps are taken in one call or one by one
// (inside a call each pass over the beads finishes a step and starts the next).
#include <gtest/gtest.h>

#include <cstring>

#include "tests/unit/test_beads.h"
#include "worker/dem/lattice_fill.h"
#include "worker/dem/simulation.h"

namespace siloflow {
namespace {

struct Outcome {
  std::vector<dem::BeadState> beads;
  std::vector<dem::ExitCrossing> crossings;
};

Outcome discharge(int threads, std::int64_t chunk_steps = 3000) {
  const dem::SimulationConfig config = testing::small_reinjecting_hopper(7);
  dem::FillSpec fill;
  fill.bead_count = 700;
  fill.seed = 7;
  dem::Simulation sim(config, dem::hexagonal_fill(config, fill), threads);
  sim.advance(6000);
  sim.set_orifice_open(true);
  Outcome out;
  for (std::int64_t done = 0; done < 18000; done += chunk_steps) {
    sim.advance(chunk_steps);
    const auto c = sim.take_crossings();
    out.crossings.insert(out.crossings.end(), c.begin(), c.end());
  }
  out.beads = sim.beads();
  return out;
}

void expect_identical(const Outcome& one, const Outcome& two) {
  ASSERT_EQ(one.beads.size(), two.beads.size());
  ASSERT_GT(one.crossings.size(), 0u) << "the test should exercise crossings and reinjection";
  EXPECT_EQ(0, std::memcmp(one.beads.data(), two.beads.data(),
                           one.beads.size() * sizeof(dem::BeadState)));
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
  dem::FillSpec fill;
  fill.bead_count = 6000;
  fill.seed = 3;
  dem::Simulation sim(config, dem::hexagonal_fill(config, fill), threads);
  sim.advance(200);
  sim.set_orifice_open(true);
  Outcome out;
  for (std::int64_t done = 0; done < 200; done += chunk_steps) sim.advance(chunk_steps);
  out.beads = sim.beads();
  return out;
}

TEST(Determinism, AWideBedGivesTheSameStateWithOneAndTwoThreadsAndStepByStep) {
  const Outcome one = wide_bed(1, 200);
  const Outcome two = wide_bed(2, 200), two_by_steps = wide_bed(2, 1);
  ASSERT_EQ(one.beads.size(), two.beads.size());
  EXPECT_EQ(0, std::memcmp(one.beads.data(), two.beads.data(),
                           one.beads.size() * sizeof(dem::BeadState)));
  ASSERT_EQ(one.beads.size(), two_by_steps.beads.size());
  EXPECT_EQ(0, std::memcmp(one.beads.data(), two_by_steps.beads.data(),
                           one.beads.size() * sizeof(dem::BeadState)));
}

}  // namespace
}  // namespace siloflow
