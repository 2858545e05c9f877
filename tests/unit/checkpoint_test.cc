// The engine's checkpoint: a state saved mid-flow and restored in a new engine with another thread
// count continues bitwise the same trajectory; a state that does not fit the run is refused with a
// clear error.
#include <gtest/gtest.h>

#include <cstring>

#include "core/dem/lattice_fill.h"
#include "core/dem/simulation.h"
#include "core/dem/state_codec.h"
#include "tests/unit/test_beads.h"

namespace siloflow {
namespace {

dem::SimulationConfig hopper() {
  return testing::small_reinjecting_hopper(11);
}

dem::FillSpec fill(int beads) {
  dem::FillSpec f;
  f.bead_count = beads;
  f.seed = 11;
  return f;
}

bool same_beads(const std::vector<dem::BeadState>& a, const std::vector<dem::BeadState>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(dem::BeadState)) == 0;
}

// Settled with the orifice closed, then flowing: contacts, crossings, reinjections.
void settle_and_flow(dem::Simulation& sim, std::int64_t flow_steps) {
  sim.advance(4000);
  sim.set_orifice_open(true);
  sim.advance(flow_steps);
}

// Restoring `bytes` into `sim` must fail with a CheckpointError that says `why`.
void expect_refused(dem::Simulation& sim, const std::string& bytes, const std::string& why) {
  dem::StateReader in(bytes);
  try {
    sim.restore_state(in);
    FAIL() << "the state must be refused: " << why;
  } catch (const dem::CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, TheEngineResumesTheSameTrajectoryWithAnotherThreadCount) {
  const auto config = hopper();
  const auto beads = dem::hexagonal_fill(config, fill(600));
  dem::Simulation reference(config, beads, 1);
  settle_and_flow(reference, 5000);
  dem::StateWriter saved;
  reference.save_state(saved);
  const auto steps_at_save = reference.step_count();
  reference.advance(6000);
  const auto reference_crossings = reference.take_crossings();
  ASSERT_GT(reference.beads_reinjected(), 0) << "the test should exercise reinjection";

  dem::Simulation resumed(config, beads, 2);
  dem::StateReader in(saved.bytes());
  resumed.restore_state(in);
  EXPECT_EQ(resumed.step_count(), steps_at_save);
  EXPECT_TRUE(resumed.orifice_open());
  resumed.advance(6000);
  const auto resumed_crossings = resumed.take_crossings();
  EXPECT_TRUE(same_beads(reference.beads(), resumed.beads()));
  ASSERT_EQ(reference_crossings.size(), resumed_crossings.size());
  EXPECT_EQ(0, std::memcmp(reference_crossings.data(), resumed_crossings.data(),
                           reference_crossings.size() * sizeof(dem::ExitCrossing)));
  EXPECT_EQ(reference.neighbour_rebuilds(), resumed.neighbour_rebuilds());
}

// A step's rebuild is decided by the drift one step back, which the state must carry: saved the
// step before a rebuild falls due, a resumed engine rebuilds in that step as the uninterrupted one
// does, and not a step later.
TEST(Checkpoint, AStateSavedTheStepBeforeARebuildResumesWithThatRebuild) {
  const auto config = hopper();
  const auto beads = dem::hexagonal_fill(config, fill(600));
  dem::Simulation reference(config, beads, 1);
  settle_and_flow(reference, 3000);
  // Step by step to the step before one that rebuilds.
  std::string saved;
  for (int s = 0; s < 2000 && saved.empty(); ++s) {
    dem::StateWriter before;
    reference.save_state(before);
    const auto rebuilds = reference.neighbour_rebuilds();
    reference.advance(1);
    if (reference.neighbour_rebuilds() > rebuilds) saved = before.bytes();
  }
  ASSERT_FALSE(saved.empty()) << "a flowing bed rebuilds every few hundred steps";
  dem::Simulation resumed(config, beads, 2);
  dem::StateReader in(saved);
  resumed.restore_state(in);
  const auto rebuilds = resumed.neighbour_rebuilds();
  resumed.advance(1);
  EXPECT_EQ(resumed.neighbour_rebuilds(), rebuilds + 1);
  reference.advance(500);
  resumed.advance(500);
  EXPECT_TRUE(same_beads(reference.beads(), resumed.beads()));
}

TEST(Checkpoint, TheEngineRefusesAStateOfAnotherConfigurationOrATruncatedOne) {
  const auto config = hopper();
  dem::Simulation sim(config, dem::hexagonal_fill(config, fill(200)), 1);
  sim.advance(100);
  dem::StateWriter saved;
  sim.save_state(saved);

  auto other = config;
  other.silo.orifice_radius_cm = 0.5;
  dem::Simulation wider(other, dem::hexagonal_fill(other, fill(200)), 1);
  dem::StateReader in(saved.bytes());
  EXPECT_THROW(wider.restore_state(in), dem::CheckpointError);

  const std::string cut = saved.bytes().substr(0, saved.bytes().size() / 2);
  dem::Simulation same(config, dem::hexagonal_fill(config, fill(200)), 1);
  expect_refused(same, cut, "cannot be read");
}

// A list whose pair has its partner before its owner is not a half list: every thread's layout of
// the pair loads relies on partners coming after owners, so such a state is refused, not run.
TEST(Checkpoint, TheEngineRefusesAStateWhoseListIsNotAHalfList) {
  const auto config = hopper();
  dem::Simulation sim(config, dem::hexagonal_fill(config, fill(200)), 1);
  sim.advance(100);
  (void)sim.take_crossings();  // the state then ends with an empty list of crossings
  const std::size_t pairs = sim.neighbour_pairs();
  ASSERT_GT(pairs, 0u);
  dem::StateWriter saved;
  sim.save_state(saved);
  // The state ends with the partners (a count, then 4 bytes each), the three springs (a count,
  // then 8 bytes each) and the crossings' count.
  std::string bytes = saved.bytes();
  const std::size_t first_partner = bytes.size() - 8 - 3 * (8 + 8 * pairs) - 4 * pairs;
  const std::uint32_t before_its_owner = 0;  // the first pair's owner is bead 0 or later
  std::memcpy(&bytes[first_partner], &before_its_owner, sizeof before_its_owner);

  dem::Simulation other(config, dem::hexagonal_fill(config, fill(200)), 2);
  expect_refused(other, bytes, "do not fit together");
}

}  // namespace
}  // namespace siloflow
