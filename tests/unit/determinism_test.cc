// The same seed gives bitwise-identical trajectories with 1 and 2 threads (a result must never
// depend on how many cores ran it).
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

Outcome discharge(int threads) {
  const dem::SimulationConfig config = testing::small_reinjecting_hopper(7);
  dem::FillSpec fill;
  fill.bead_count = 700;
  fill.seed = 7;
  dem::Simulation sim(config, dem::hexagonal_fill(config, fill), threads);
  sim.advance(6000);
  sim.set_orifice_open(true);
  Outcome out;
  for (int chunk = 0; chunk < 6; ++chunk) {
    sim.advance(3000);
    const auto c = sim.take_crossings();
    out.crossings.insert(out.crossings.end(), c.begin(), c.end());
  }
  out.beads = sim.beads();
  return out;
}

TEST(Determinism, OneAndTwoThreadsGiveBitwiseIdenticalStates) {
  const Outcome one = discharge(1), two = discharge(2);
  ASSERT_EQ(one.beads.size(), two.beads.size());
  ASSERT_GT(one.crossings.size(), 0u) << "the test should exercise crossings and reinjection";
  EXPECT_EQ(0, std::memcmp(one.beads.data(), two.beads.data(),
                           one.beads.size() * sizeof(dem::BeadState)));
  ASSERT_EQ(one.crossings.size(), two.crossings.size());
  EXPECT_EQ(0, std::memcmp(one.crossings.data(), two.crossings.data(),
                           one.crossings.size() * sizeof(dem::ExitCrossing)));
}

}  // namespace
}  // namespace siloflow
